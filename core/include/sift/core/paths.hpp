#pragma once
// Paths as the files sift writes record them. A fit file, a report or a study's summary names the files
// it was made from; written as the writer's command line gave them, they would carry one machine's
// absolute paths (/tmp/st/...) and break when the folder moves. Relative to the written file's own
// folder, they stay true for a moved folder and a clone of the repository (docs/models.md, "Provenance of
// a fit").
#include <string>

namespace sift::core {

/// `path` relative to the folder of `written_file` (a file about to be written, which need not exist),
/// where `path` names an existing file; otherwise (a name, a file that is not there, an empty
/// `written_file`) `path` unchanged.
std::string path_relative_to_file(const std::string& path, const std::string& written_file);

}  // namespace sift::core
