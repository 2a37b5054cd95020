// The XDMF sidecar of a run file (run_file_xdmf.hpp).
#include "run_file_xdmf.hpp"

#include <filesystem>
#include <fstream>
#include <ostream>

#include "sift/core/errors.hpp"

namespace sift::core::run_schema {

namespace fs = std::filesystem;

std::string xdmf_path_for(const std::string& path) {
  return fs::path(path).replace_extension(".xdmf").string();
}

// One Polyvertex grid per non-empty frame, each taking a hyperslab (frame t, its first n particles) of the
// padded (frames x max_particles [x 3]) value datasets. Empty frames are left out: a zero-size hyperslab is
// not something every XDMF reader accepts.
void write_xdmf(const std::string& xdmf_path, const std::string& h5_name, const FrameIndex& f) {
  const std::string tmp = xdmf_path + ".tmp";
  {
    std::ofstream os(tmp, std::ios::trunc);
    if (!os) throw RuntimeFailure("cannot write " + tmp);
    os.precision(17);
    const hsize_t frames = f.counts.size();
    const hsize_t m = f.max_particles;
    os << "<?xml version=\"1.0\" ?>\n<!DOCTYPE Xdmf SYSTEM \"Xdmf.dtd\" []>\n"
       << "<Xdmf Version=\"2.0\">\n <Domain>\n"
       << "  <Grid Name=\"deck\" GridType=\"Collection\" CollectionType=\"Temporal\">\n";
    auto slab = [&](std::ostream& o, hsize_t t, hsize_t n, const char* elem, int comps, const char* num_type,
                    int precision) {
      const bool vec = comps == 3;
      o << "     <DataItem ItemType=\"HyperSlab\" Dimensions=\"" << n << (vec ? " 3" : "") << "\">\n"
        << "      <DataItem Dimensions=\"3 " << (vec ? 3 : 2) << "\" Format=\"XML\">" << t << " 0"
        << (vec ? " 0" : "") << "  1 1" << (vec ? " 1" : "") << "  1 " << n << (vec ? " 3" : "")
        << "</DataItem>\n"
        << "      <DataItem Dimensions=\"" << frames << " " << m << (vec ? " 3" : "") << "\" NumberType=\""
        << num_type << "\" Precision=\"" << precision << "\" Format=\"HDF\">" << h5_name << ":" << kDeck
        << "/" << elem << "/value</DataItem>\n"
        << "     </DataItem>\n";
    };
    for (hsize_t t = 0; t < frames; ++t) {
      const auto n = static_cast<hsize_t>(f.counts[t]);
      if (n == 0) continue;
      os << "   <Grid Name=\"step " << f.steps[t] << "\" GridType=\"Uniform\">\n"
         << "    <Time Value=\"" << f.times[t] << "\"/>\n"
         << "    <Topology TopologyType=\"Polyvertex\" NumberOfElements=\"" << n
         << "\" NodesPerElement=\"1\"/>\n"
         << "    <Geometry GeometryType=\"XYZ\">\n";
      slab(os, t, n, "position", 3, "Float", 8);
      os << "    </Geometry>\n";
      os << "    <Attribute Name=\"velocity\" AttributeType=\"Vector\" Center=\"Node\">\n";
      slab(os, t, n, "velocity", 3, "Float", 8);
      os << "    </Attribute>\n    <Attribute Name=\"diameter\" AttributeType=\"Scalar\" Center=\"Node\">\n";
      slab(os, t, n, "diameter", 1, "Float", 8);
      os << "    </Attribute>\n    <Attribute Name=\"size_class\" AttributeType=\"Scalar\" "
            "Center=\"Node\">\n";
      slab(os, t, n, "size_class", 1, "Int", 4);
      os << "    </Attribute>\n    <Attribute Name=\"id\" AttributeType=\"Scalar\" Center=\"Node\">\n";
      slab(os, t, n, "id", 1, "UInt", 8);
      os << "    </Attribute>\n   </Grid>\n";
    }
    os << "  </Grid>\n </Domain>\n</Xdmf>\n";
    if (!os) throw RuntimeFailure("cannot write " + tmp);
  }
  fs::rename(tmp, xdmf_path);
}

}  // namespace sift::core::run_schema
