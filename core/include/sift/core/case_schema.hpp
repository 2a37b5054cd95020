#pragma once
// The case file's keys in one table: section, key, unit, kind, allowed range, required or default, meaning,
// and for the design keys that `sift predict --vary` sweeps, how to set one on a ScreenDesign. The loader
// (core/src/case.cpp), `predict --vary` and the user guide's key tables (checked by
// tests/core/test_case_schema.cpp) all take them from here, so that a range or default is written once.
// Each key is a parameter carrying its unit and bounds (as Dyssol's unit parameters do); the table is
// constant. Rules that tie several keys together beyond one bound (a width of whole pitches, mass
// fractions that sum to 1, a time step under the stability limit) are the loader's.
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "sift/core/feed.hpp"
#include "sift/core/screen_design.hpp"

namespace sift::core {

enum class KeyKind { kNumber, kInteger, kString, kNumberArray };

/// The allowed values of a numeric key (of each element of an array): from lo to hi, each end open or
/// closed. Where `hi_key` names another key ("deck.length_mm"), the upper bound is that key's value in the
/// case, in the same unit, and `hi` is unused: the loader reads that key first and applies it.
struct KeyRange {
  double lo = 0;
  double hi = 0;
  bool lo_open = false;
  bool hi_open = false;
  std::string_view hi_key = {};

  /// Whether v (finite) lies in the range, `hi` standing for the upper bound.
  bool contains(double v, double hi_value) const;
  bool contains(double v) const { return contains(v, hi); }
};

struct CaseKey {
  std::string_view section;  // "deck", "vibration", "material", "deck_contact", "feed", "run"
  std::string_view key;      // as in the file: "aperture_x_mm"
  std::string_view unit;     // as the user guide writes it: "mm", "kg/m³", "—" (none)
  KeyKind kind = KeyKind::kNumber;
  KeyRange range;  // unused for strings
  bool required = false;
  /// The value an absent optional key takes, in `unit`. An optional key without one is derived by the
  /// loader when absent (`default_note` says how: "automatic") or, for a string, empty.
  std::optional<double> default_value;
  std::string_view default_note;
  /// Beyond the range, what the loader checks with other keys ("a whole number of pitches a_x + b_x"),
  /// in the user guide's words; empty when nothing.
  std::string_view note;
  std::string_view meaning;  // one line
  /// Design keys that `sift predict --vary` may sweep: sets the key's value (in `unit`) on a design.
  void (*set_design)(ScreenDesign&, double) = nullptr;
  /// The feed key `sift predict --vary` may sweep (the feed rate): sets the key's value on a feed.
  void (*set_feed)(Feed&, double) = nullptr;

  /// Whether `sift predict --vary` may sweep the key (it sets a design or a feed).
  bool sweepable() const { return set_design != nullptr || set_feed != nullptr; }
  /// Sets the key's value (in `unit`) on the design or the feed it belongs to; a sweepable key only.
  void set(ScreenDesign& design, Feed& feed, double value) const {
    if (set_design) set_design(design, value);
    if (set_feed) set_feed(feed, value);
  }

  std::string field() const;  // "deck.aperture_x_mm"
};

/// Every key of a case file, grouped by section in file order.
const std::vector<CaseKey>& case_schema();

/// The key `key` of [section]; a std::out_of_range when the schema has none (a programming error).
const CaseKey& case_key(std::string_view section, std::string_view key);
/// The key named "section.key", or nullptr.
const CaseKey* find_case_key(std::string_view field);

/// The keys `sift predict --vary` may sweep (the design keys and the feed rate), in schema order.
std::vector<const CaseKey*> sweepable_keys();

/// A number as the loader's messages write it: 10 significant digits, "inf" for infinity.
std::string format_number(double v);

/// The range as the loader's messages write it: "(0, 1000]", "[-45, 45]", "(0, inf)". A bound set by
/// another key is written as that key's value when `hi_value` is given (the loader's messages), else as
/// the key's name: "[0, deck.length_mm]".
std::string format_range(const KeyRange& r, std::optional<double> hi_value = std::nullopt);

/// The key's allowed values as the user guide's range column writes them: the range ("string" for a
/// string; "each in " the range for an array), then ", " and the note if any, then "; default " and the
/// default (its value, `default_note`, or "empty") for an optional key.
std::string guide_range_text(const CaseKey& k);

}  // namespace sift::core
