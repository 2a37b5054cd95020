#pragma once
// The workflows' printf-style log lines (private): one formatted line to a LogSink, or to stderr.
#include <cstdarg>
#include <cstdio>
#include <string>

#include "sift/workflows/log.hpp"

namespace sift::workflows::detail {

/// Formats like printf (without the trailing newline) and hands the line to `sink` (stderr when empty).
__attribute__((format(printf, 2, 3))) inline void log_line(const LogSink& sink, const char* format, ...) {
  va_list args;
  va_start(args, format);
  va_list copy;
  va_copy(copy, args);
  const int n = std::vsnprintf(nullptr, 0, format, copy);
  va_end(copy);
  std::string line(n > 0 ? static_cast<std::size_t>(n) : 0, '\0');
  if (n > 0) std::vsnprintf(line.data(), line.size() + 1, format, args);
  va_end(args);
  if (sink)
    sink(line);
  else
    std::fprintf(stderr, "%s\n", line.c_str());
}

}  // namespace sift::workflows::detail
