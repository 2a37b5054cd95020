#pragma once
// Private to sift_report: numbers as text for captions, legends and tables.
#include <cmath>
#include <cstdio>
#include <string>

namespace sift::report::detail {

/// x in the printf format `spec`, or `missing` where x is not a finite number.
inline std::string format_number(double x, const char* spec, const char* missing) {
  if (!std::isfinite(x)) return missing;
  char buf[64];
  std::snprintf(buf, sizeof buf, spec, x);
  return buf;
}

}  // namespace sift::report::detail
