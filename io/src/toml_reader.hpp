#pragma once
// Reading validated TOML tables (private to io): every value checked against its range, every key
// consumed, anything left over a typo. Used by the case, study, goal and space loaders.
#include <toml++/toml.h>

#include <cmath>
#include <fstream>
#include <limits>
#include <optional>
#include <set>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "sift/core/case_schema.hpp"
#include "sift/core/errors.hpp"

namespace sift::core::detail {

/// A TOML value as an InputError quotes it: strings in quotes, tables and arrays named.
inline std::string describe(const toml::node& node) {
  if (node.is_table()) return "(a table)";
  if (node.is_array()) return "(an array)";
  std::ostringstream os;
  node.visit([&](auto&& v) {
    if constexpr (toml::is_string<decltype(v)>)
      os << '"' << v.get() << '"';
    else if constexpr (toml::is_value<decltype(v)>)
      os << v.get();
  });
  return os.str();
}

/// The text of a TOML file (case, study, goal, space: `what` names it in the error).
inline std::string read_toml_file(const std::string& path, const std::string& what) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(what, path, "a readable TOML file");
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

/// Reads one TOML table, remembering which keys were consumed so that anything left is a typo.
class TableReader {
 public:
  TableReader(const toml::table* table, std::string name) : table_(table), name_(std::move(name)) {}

  bool present(const std::string& key) const { return table_ && table_->contains(key); }

  /// A number in [lo, hi] (open at the ends flagged). Missing and required: error.
  std::optional<double> number(const std::string& key, double lo, double hi, bool required,
                               bool lo_open = false, bool hi_open = false) {
    used_.insert(key);
    const std::string field = name_ + "." + key;
    if (!present(key)) {
      if (required) throw InputError(field, "(missing)", "a number in " + range(lo, hi, lo_open, hi_open));
      return std::nullopt;
    }
    const auto& node = *table_->get(key);
    std::optional<double> v;
    if (auto f = node.value_exact<double>())
      v = *f;
    else if (auto i = node.value_exact<int64_t>())
      v = static_cast<double>(*i);
    if (!v) throw InputError(field, describe(node), "a number in " + range(lo, hi, lo_open, hi_open));
    if (!as_range(lo, hi, lo_open, hi_open).contains(*v))
      throw InputError(field, fmt_num(*v), range(lo, hi, lo_open, hi_open));
    return v;
  }

  /// An integer in [lo, hi]; `allowed_text` replaces the "an integer in [lo, hi]" of messages where given.
  std::optional<int64_t> integer(const std::string& key, int64_t lo, int64_t hi, bool required,
                                 const std::string& allowed_text = "") {
    used_.insert(key);
    const std::string field = name_ + "." + key;
    const std::string allowed =
        !allowed_text.empty() ? allowed_text
                              : "an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]";
    if (!present(key)) {
      if (required) throw InputError(field, "(missing)", allowed);
      return std::nullopt;
    }
    const auto& node = *table_->get(key);
    auto i = node.value_exact<int64_t>();
    if (!i) throw InputError(field, describe(node), allowed);
    if (*i < lo || *i > hi) throw InputError(field, std::to_string(*i), allowed);
    return i;
  }

  /// An array of integers in [lo, hi]; missing: nullopt.
  std::optional<std::vector<int64_t>> integers(const std::string& key, int64_t lo, int64_t hi) {
    used_.insert(key);
    const std::string field = name_ + "." + key;
    const std::string allowed =
        "an array of integers in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]";
    if (!present(key)) return std::nullopt;
    const auto* arr = table_->get(key)->as_array();
    if (!arr || arr->empty())
      throw InputError(field, describe(*table_->get(key)), "a non-empty " + allowed.substr(3));
    std::vector<int64_t> out;
    for (size_t k = 0; k < arr->size(); ++k) {
      auto i = arr->get(k)->value_exact<int64_t>();
      const std::string item = field + "[" + std::to_string(k) + "]";
      if (!i) throw InputError(item, describe(*arr->get(k)), allowed);
      if (*i < lo || *i > hi) throw InputError(item, std::to_string(*i), allowed);
      out.push_back(*i);
    }
    return out;
  }

  /// An array of strings; missing: nullopt.
  std::optional<std::vector<std::string>> strings(const std::string& key) {
    used_.insert(key);
    if (!present(key)) return std::nullopt;
    const std::string field = name_ + "." + key;
    const auto* arr = table_->get(key)->as_array();
    if (!arr) throw InputError(field, describe(*table_->get(key)), "an array of strings");
    std::vector<std::string> out;
    for (size_t k = 0; k < arr->size(); ++k) {
      auto s = arr->get(k)->value_exact<std::string>();
      if (!s) throw InputError(field + "[" + std::to_string(k) + "]", describe(*arr->get(k)), "a string");
      out.push_back(*s);
    }
    return out;
  }

  /// One of `allowed` (quoted in messages); `fallback` when the key is absent.
  std::string choice(const std::string& key, const std::vector<std::string>& allowed,
                     const std::string& fallback) {
    const auto v = string(key);
    if (!v) return fallback;
    for (const auto& a : allowed)
      if (*v == a) return *v;
    std::string list;
    for (const auto& a : allowed) list += (list.empty() ? "" : " or ") + ("\"" + a + "\"");
    throw InputError(name_ + "." + key, "\"" + *v + "\"", list);
  }

  std::optional<std::string> string(const std::string& key) {
    used_.insert(key);
    if (!present(key)) return std::nullopt;
    const auto& node = *table_->get(key);
    auto s = node.value_exact<std::string>();
    if (!s) throw InputError(name_ + "." + key, describe(node), "a string");
    return s;
  }

  /// The same with a case key's range (core/case_schema.hpp): files that name a case quantity (an
  /// exploration's candidate apertures) hold what a case file may hold. The bound must not be another key's.
  std::optional<double> number(const std::string& key, const KeyRange& r, bool required) {
    return number(key, r.lo, r.hi, required, r.lo_open, r.hi_open);
  }
  std::vector<double> numbers(const std::string& key, const KeyRange& r) {
    return numbers(key, r.lo, r.hi, r.lo_open, r.hi_open);
  }

  /// `key = [lo, hi]`: two numbers in the range r, lo <= hi (an exploration's grid, an optimisation's
  /// bounds on a design key), in the file's unit.
  std::pair<double, double> bounds(const std::string& key, const KeyRange& r) {
    const std::string field = name_ + "." + key;
    const auto v = numbers(key, r);
    if (v.size() != 2)
      throw InputError(field, "(" + std::to_string(v.size()) + " values)",
                       "[lo, hi], each in " + format_range(r) + ", lo <= hi");
    if (v[0] > v[1])
      throw InputError(field, "[" + fmt_num(v[0]) + ", " + fmt_num(v[1]) + "]", "[lo, hi] with lo <= hi");
    return {v[0], v[1]};
  }

  std::vector<double> numbers(const std::string& key, double lo, double hi, bool lo_open,
                              bool hi_open = false) {
    used_.insert(key);
    const std::string field = name_ + "." + key;
    const std::string allowed = "a non-empty array of numbers in " + range(lo, hi, lo_open, hi_open);
    if (!present(key)) throw InputError(field, "(missing)", allowed);
    const auto* arr = table_->get(key)->as_array();
    if (!arr || arr->empty()) throw InputError(field, describe(*table_->get(key)), allowed);
    std::vector<double> out;
    for (size_t k = 0; k < arr->size(); ++k) {
      const auto& node = *arr->get(k);
      std::optional<double> v;
      if (auto f = node.value_exact<double>())
        v = *f;
      else if (auto i = node.value_exact<int64_t>())
        v = static_cast<double>(*i);
      const std::string item = field + "[" + std::to_string(k) + "]";
      if (!v) throw InputError(item, describe(node), allowed);
      if (!as_range(lo, hi, lo_open, hi_open).contains(*v))
        throw InputError(item, fmt_num(*v), range(lo, hi, lo_open, hi_open));
      out.push_back(*v);
    }
    return out;
  }

  void reject_unknown() const {
    if (!table_) return;
    for (const auto& [k, v] : *table_) {
      const std::string key(k.str());
      // An empty key ("" = 1) is shown quoted, so that the message names it.
      if (!used_.count(key))
        throw InputError(name_ + "." + (key.empty() ? std::string("\"\"") : key), describe(v),
                         "no such key in [" + name_ + "]");
    }
  }

 private:
  static KeyRange as_range(double lo, double hi, bool lo_open, bool hi_open) {
    KeyRange r;
    r.lo = lo;
    r.hi = hi;
    r.lo_open = lo_open;
    r.hi_open = hi_open;
    return r;
  }
  static std::string range(double lo, double hi, bool lo_open, bool hi_open) {
    return format_range(as_range(lo, hi, lo_open, hi_open));
  }
  static std::string describe_node(const toml::node& node) { return describe(node); }
  const toml::table* table_;
  std::string name_;
  std::set<std::string> used_;
};

/// toml++ 3.3.0 (Debian 12) tests a non-ASCII character for Unicode whitespace with a table that reaches
/// __builtin_unreachable (undefined behaviour) for most of U+00A1..U+0499 and more (found by fuzzing:
/// docs/testing.md, "Fuzzing"). It makes that test on such a character in code (outside strings and
/// comments, where TOML allows none) and after a backslash in a string (a line-ending backslash trims
/// whitespace). So a document reaches toml++ only when (1) no backslash is followed, past whitespace, by a
/// non-ASCII byte (no TOML escape is), and (2) its copy with every non-ASCII byte replaced by '~' parses:
/// '~' is valid inside strings and comments and nowhere else, so the copy parses exactly when every
/// non-ASCII byte is inside a string or a comment, and toml++ never sees a non-ASCII byte while parsing it.
/// Throws an InputError with the copy's parse error or the backslash's position; returns when the original
/// may be parsed.
inline void refuse_what_toml_cannot_parse(const std::string& text, const std::string& origin) {
  std::size_t line = 1, column = 0;
  for (std::size_t i = 0; i < text.size(); ++i) {
    ++column;
    if (text[i] == '\n') {
      ++line;
      column = 0;
    } else if (text[i] == '\\') {
      const std::size_t next = text.find_first_not_of(" \t\r\n", i + 1);
      if (next < text.size() && static_cast<unsigned char>(text[next]) >= 0x80)
        throw InputError(origin + ":" + std::to_string(line) + ":" + std::to_string(column), "(TOML syntax)",
                         "valid TOML: a backslash followed by an escape (b t n f r \" \\ u U) or a line end");
    }
  }
  std::string ascii = text;
  bool any = false;
  for (char& c : ascii)
    if (static_cast<unsigned char>(c) >= 0x80) {
      c = '~';
      any = true;
    }
  if (!any) return;
  try {
    (void)toml::parse(ascii, origin);
  } catch (const toml::parse_error& e) {
    std::ostringstream where;
    where << origin << ":" << e.source().begin.line << ":" << e.source().begin.column;
    throw InputError(where.str(), "(TOML syntax)",
                     "valid TOML, with non-ASCII characters only in strings and comments: " +
                         std::string(e.description()));
  }
}

/// The TOML document in `text`, or an InputError naming origin:line:column and what the parser says.
/// Each root key must be one of `sections` (the file kind's tables): anything else is a typo.
inline toml::table parse_toml(const std::string& text, const std::string& origin,
                              const std::set<std::string>& sections, const std::string& sections_list) {
  refuse_what_toml_cannot_parse(text, origin);
  toml::table root;
  try {
    root = toml::parse(text, origin);
  } catch (const toml::parse_error& e) {
    std::ostringstream where;
    where << origin << ":" << e.source().begin.line << ":" << e.source().begin.column;
    throw InputError(where.str(), "(TOML syntax)",
                     std::string("valid TOML: ") + std::string(e.description()));
  }
  for (const auto& [k, v] : root)
    if (!sections.count(std::string(k.str())))
      throw InputError(k.str().empty() ? std::string("\"\" (an empty key)") : std::string(k.str()),
                       "(unknown section)", sections_list);
  return root;
}

}  // namespace sift::core::detail
