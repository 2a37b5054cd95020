#pragma once
// Where a workflow's progress lines go. The workflows run for hours and say what they do as they go (a run
// started, resumed, done, failed; a progress line every so often); the command line prints these lines on
// stderr, and a caller that has its own log (a Python binding, a test) passes its own sink.
#include <functional>
#include <string>

namespace sift::workflows {

/// Receives one line at a time, without its newline. Empty: the line goes to stderr, as `sift` prints it.
using LogSink = std::function<void(const std::string& line)>;

}  // namespace sift::workflows
