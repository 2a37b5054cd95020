#pragma once
// The case file: a core::Case as TOML (keys carry their unit: aperture_x_mm, frequency_hz, ...; the keys and
// their ranges: docs/user-guide.md, "Case files"). Unknown keys, missing keys, wrong types and out-of-range
// values are InputErrors naming the key, value and allowed range.
#include <string>

#include "sift/core/case.hpp"

namespace sift::core {

/// Parse and validate a case. `origin` names the source in messages (a path or "<string>").
Case parse_case(const std::string& toml_text, const std::string& origin = "<string>");
Case load_case(const std::string& path);

}  // namespace sift::core
