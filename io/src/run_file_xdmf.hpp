#pragma once
// The XDMF sidecar of a run file (docs/run-file.md): RUN.xdmf, which points ParaView at the snapshot
// datasets of RUN.h5. Private to io; rewritten by the writer whenever it publishes the run file.
#include <string>

#include "run_file_schema.hpp"

namespace sift::core::run_schema {

/// RUN.xdmf for RUN.h5.
std::string xdmf_path_for(const std::string& path);

/// Writes the sidecar of the frames `f` of the run file named `h5_name` (relative to the sidecar), whole
/// or not at all (through a temporary and a rename).
void write_xdmf(const std::string& xdmf_path, const std::string& h5_name, const FrameIndex& f);

}  // namespace sift::core::run_schema
