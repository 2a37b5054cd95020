#pragma once
// Errors that reach the user. An InputError is bad input (exit status 2): it names the field,
// the offending value and what would have been allowed, so the user can fix the file or flag.
#include <sstream>
#include <stdexcept>
#include <string>

namespace sift::core {

class InputError : public std::runtime_error {
 public:
  InputError(std::string field, std::string value, std::string allowed)
      : std::runtime_error(field + " = " + value + ": allowed " + allowed),
        field_(std::move(field)),
        value_(std::move(value)),
        allowed_(std::move(allowed)) {}
  const std::string& field() const { return field_; }
  const std::string& value() const { return value_; }
  const std::string& allowed() const { return allowed_; }

 private:
  std::string field_, value_, allowed_;
};

namespace detail {
/// A number as an InputError quotes it: 10 significant digits, enough to tell a value from its bound.
inline std::string fmt_num(double v) {
  std::ostringstream os;
  os.precision(10);
  os << v;
  return os.str();
}
}  // namespace detail

/// A failure that is not the user's input (I/O, numerical breakdown): exit status 1.
class RuntimeFailure : public std::runtime_error {
  using std::runtime_error::runtime_error;
};

}  // namespace sift::core
