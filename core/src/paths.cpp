#include "sift/core/paths.hpp"

#include <filesystem>
#include <system_error>

namespace sift::core {

std::string path_relative_to_file(const std::string& path, const std::string& written_file) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (written_file.empty() || path.empty() || !fs::is_regular_file(path, ec)) return path;
  fs::path dir = fs::path(written_file).parent_path();
  if (dir.empty()) dir = ".";
  // Both through weakly_canonical, so that symbolic links and ".." resolve alike on the two sides.
  const fs::path from = fs::weakly_canonical(fs::absolute(dir, ec), ec);
  if (ec) return path;
  const fs::path to = fs::weakly_canonical(fs::absolute(path, ec), ec);
  if (ec) return path;
  const fs::path rel = to.lexically_relative(from);
  return rel.empty() ? path : rel.generic_string();
}

}  // namespace sift::core
