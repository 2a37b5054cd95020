#include "sift/report/figures.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <filesystem>

#include "format_number.hpp"
#include "sift/core/units.hpp"
#include "sift/process_models/probability.hpp"

namespace sift::report {
namespace {

using core::units::to_mm;

std::string num(double x, const char* spec = "%.3g") {
  return detail::format_number(x, spec, "-");
}

std::string fit_label(const FitReport& f) {
  return f.model + " (" + std::filesystem::path(f.source).stem().string() + ")";
}

std::string class_label(double diameter) {
  return "d = " + num(to_mm(diameter)) + " mm";
}

void push(Series& s, double x, double y, double lo, double hi) {
  s.x.push_back(x);
  s.y.push_back(y);
  s.y_low.push_back(lo);
  s.y_high.push_back(hi);
}

Series make(std::string title, SeriesKind kind, int style) {
  Series s;
  s.title = std::move(title);
  s.kind = kind;
  s.color = s.point = s.dash = style;
  return s;
}

Figure passing_figure(const ReportData& data, const DesignReport& d) {
  Figure f;
  f.id = "passing-" + slug(d.name);
  f.section = "Passing per size class";
  f.title = "Passing per size class: " + d.name;
  f.caption =
      "Percentage of each class's feed (by mass) that passed the deck in the steady window. DEM points "
      "with 95 % Wilson intervals of the passed count; lines: each fitted model predicted on this "
      "design with its feed.";
  f.x_label = "particle diameter d (mm)";
  f.y_label = "passing (% of class feed)";
  f.y_range = {{-2.0, 102.0}};
  double dmax = 0;
  Series dem = make("DEM", SeriesKind::kErrorBars, 0);
  for (const auto& c : d.classes) {
    push(dem, to_mm(c.diameter), c.percent_passing, c.percent_ci.low, c.percent_ci.high);
    dmax = std::max(dmax, to_mm(c.diameter));
  }
  f.series.push_back(std::move(dem));
  for (const auto& m : d.models) {
    Series s = make(fit_label(data.fits[m.fit]), SeriesKind::kLinesPoints, static_cast<int>(m.fit) + 1);
    for (std::size_t i = 0; i < m.percent_passing.size() && i < d.classes.size(); ++i)
      push(s, to_mm(d.classes[i].diameter), m.percent_passing[i], NAN, NAN);
    f.series.push_back(std::move(s));
  }
  f.x_range = {{0.0, 1.1 * dmax}};
  return f;
}

Figure along_deck_figure(const DesignReport& d) {
  Figure f;
  f.id = "along-deck-" + slug(d.name);
  f.section = "Passing along the deck";
  f.title = "Along-deck distribution of passing: " + d.name;
  f.caption = "Mass passed through each of " + std::to_string(d.segments) +
              " equal deck segments, as a percentage of the class's feed, plotted at the segment centre "
              "(feed end at 0). Intervals: 95 % Wilson intervals of the count in the segment.";
  f.x_label = "position along the deck y (mm)";
  f.y_label = "passed in segment (% of class feed)";
  f.x_range = {{0.0, to_mm(d.design.length)}};
  for (std::size_t i = 0; i < d.classes.size(); ++i) {
    const auto& c = d.classes[i];
    Series s = make(class_label(c.diameter), SeriesKind::kErrorLines, static_cast<int>(i));
    const double seg = d.design.length / static_cast<double>(c.along_deck_percent.size());
    for (std::size_t k = 0; k < c.along_deck_percent.size(); ++k)
      push(s, to_mm((static_cast<double>(k) + 0.5) * seg), c.along_deck_percent[k], c.along_deck_ci[k].low,
           c.along_deck_ci[k].high);
    f.series.push_back(std::move(s));
  }
  return f;
}

Figure probability_figure(const ReportData& data, const DesignReport& d) {
  Figure f;
  const double a = limiting_aperture(d.design);
  f.id = "p-attempt-" + slug(d.name);
  f.section = "Probability of passage per attempt";
  f.title = "Probability of passage per attempt: " + d.name;
  f.caption =
      "DEM: passes / attempts per class with 95 % Wilson intervals (attempts begun in the steady "
      "window). Geometric: Gaudin's law (a_x - d)(a_y - d)/(p_x p_y). Fitted: the probability law of "
      "each fitted Whiten-White model on this design (kinetic models have none). a = min(a_x, a_y) = " +
      num(to_mm(a)) + " mm.";
  f.x_label = "relative size d/a (-)";
  f.y_label = "probability of passage per attempt p (-)";
  double xmax = 1.05;
  Series dem = make("DEM", SeriesKind::kErrorBars, 0);
  for (const auto& c : d.classes) {
    if (c.attempts <= 0 || !std::isfinite(c.p_attempt)) continue;
    push(dem, c.diameter / a, c.p_attempt, c.p_ci_low, c.p_ci_high);
    xmax = std::max(xmax, c.diameter / a + 0.05);
  }
  f.series.push_back(std::move(dem));
  constexpr int kGrid = 200;
  auto curve = [&](Series s, auto&& p) {
    for (int k = 0; k <= kGrid; ++k) {
      const double x = xmax * k / kGrid;
      push(s, x, p(x * a), NAN, NAN);
    }
    f.series.push_back(std::move(s));
  };
  curve(make("geometric (Gaudin)", SeriesKind::kLines, 1),
        [&](double dd) { return process_models::GeometricProbability::probability(d.design, dd, {}); });
  for (std::size_t k = 0; k < data.fits.size(); ++k) {
    const auto& fit = data.fits[k];
    if (!fit.entry.probability) continue;
    curve(make(fit_label(fit), SeriesKind::kLines, static_cast<int>(k) + 2),
          [&](double dd) { return fit.entry.probability(d.design, dd, fit.theta); });
  }
  f.x_range = {{0.0, xmax}};
  f.y_range = {{0.0, std::max(0.05, 1.1 * d.design.open_area())}};
  return f;
}

Figure histogram_figure(const DesignReport& d) {
  Figure f;
  f.id = "attempts-" + slug(d.name);
  f.section = "Attempt number at passage";
  f.title = "Attempt number at passage: " + d.name;
  f.caption =
      "Points: undersize particles that passed at their k-th attempt (steady window). Lines: the "
      "geometric law N (1 - p)^(k-1) p that independent attempts imply, with p = 1 / mean attempt "
      "number at passage and N the number passed; the chi-square p-value tests the points against "
      "it. Empty bins are not drawn (log scale).";
  f.x_label = "attempt number at passage k (-)";
  f.y_label = "particles passed at attempt k (-)";
  f.log_y = true;
  f.key = "top right";
  int kmax = 1;
  for (std::size_t i = 0; i < d.classes.size(); ++i) {
    const auto& c = d.classes[i];
    double total = 0;
    for (auto n : c.attempts_to_pass_histogram) total += static_cast<double>(n);
    if (total <= 0 || !std::isfinite(c.mean_attempts_to_pass) || c.mean_attempts_to_pass < 1) continue;
    const int style = static_cast<int>(i);
    Series pts = make(class_label(c.diameter) + " DEM", SeriesKind::kPoints, style);
    for (std::size_t k = 0; k < c.attempts_to_pass_histogram.size(); ++k) {
      if (c.attempts_to_pass_histogram[k] <= 0) continue;
      push(pts, static_cast<double>(k + 1), static_cast<double>(c.attempts_to_pass_histogram[k]), NAN, NAN);
      kmax = std::max(kmax, static_cast<int>(k + 1));
    }
    const double p = 1.0 / c.mean_attempts_to_pass;
    Series law = make(class_label(c.diameter) + " geometric p = " + num(p, "%.3f") + ", chi-square p-value " +
                          num(c.geometric_law_p_value, "%.2g"),
                      SeriesKind::kLines, style);
    for (std::size_t k = 1; k <= c.attempts_to_pass_histogram.size(); ++k) {
      const double expected = total * std::pow(1.0 - p, static_cast<double>(k) - 1.0) * p;
      // Below a tenth of a particle the law says "none expected": stop before the log axis runs away.
      if (expected < 0.1) break;
      push(law, static_cast<double>(k), expected, NAN, NAN);
    }
    f.series.push_back(std::move(pts));
    f.series.push_back(std::move(law));
  }
  f.x_range = {{0.5, kmax + 0.5}};
  return f;
}

Figure partition_figure(const ReportData& data) {
  Figure f;
  f.id = "partition";
  f.section = "Partition curves";
  f.title = "Partition curves to oversize (DEM)";
  f.caption =
      "Reference stream: the oversize. E(d) = fraction of the class's feed that reports over the "
      "discharge end = 1 - fraction passing, with the 95 % Wilson interval of the passed count; d50 is "
      "where E = 0.5 (interpolated in ln d). Log size axis.";
  f.x_label = "particle diameter d (mm)";
  f.y_label = "partition to oversize E (-)";
  f.log_x = true;
  f.key = "bottom right";
  f.y_range = {{-0.02, 1.02}};
  double lo = 0, hi = 0;
  for (const auto& d : data.designs) {
    for (const auto& c : d.classes) {
      const double mm = to_mm(c.diameter);
      if (std::find(f.x_tics.begin(), f.x_tics.end(), mm) == f.x_tics.end()) f.x_tics.push_back(mm);
      lo = lo == 0 ? mm : std::min(lo, mm);
      hi = std::max(hi, mm);
    }
  }
  std::sort(f.x_tics.begin(), f.x_tics.end());
  if (hi > 0) f.x_range = {{lo / 1.15, hi * 1.15}};
  for (std::size_t j = 0; j < data.designs.size(); ++j) {
    const auto& d = data.designs[j];
    Series s = make(d.name + ", d50 = " + num(to_mm(d.partition.d50)) + " mm", SeriesKind::kErrorLines,
                    static_cast<int>(j));
    for (const auto& c : d.classes)
      push(s, to_mm(c.diameter), c.partition_to_oversize, c.partition_ci.low, c.partition_ci.high);
    f.series.push_back(std::move(s));
  }
  return f;
}

Figure parity_figure(const ReportData& data) {
  Figure f;
  f.id = "parity";
  f.section = "Model against DEM";
  f.title = "Parity: model against DEM, % passing per class";
  f.caption =
      "Each point is one size class of one design. Fitted: the model with the parameters fitted to "
      "all designs (from the fit file). Held out: leave-one-design-out predictions, the design left "
      "out of the fit that predicts it. Points on the diagonal agree.";
  f.x_label = "DEM passing (% of class feed)";
  f.y_label = "model passing (% of class feed)";
  f.x_range = {{-2.0, 102.0}};
  f.y_range = {{-2.0, 102.0}};
  f.key = "top left";
  Series diagonal = make("model = DEM", SeriesKind::kLines, 7);
  push(diagonal, 0.0, 0.0, NAN, NAN);
  push(diagonal, 100.0, 100.0, NAN, NAN);
  f.series.push_back(std::move(diagonal));
  for (std::size_t k = 0; k < data.fits.size(); ++k) {
    const auto& fit = data.fits[k];
    for (bool held : {false, true}) {
      Series s =
          make(fit_label(fit) + (held ? " held out" : " fitted"), SeriesKind::kPoints, static_cast<int>(k));
      s.point = 2 * static_cast<int>(k) + (held ? 1 : 0);
      for (const auto& p : fit.parity)
        if (p.held_out == held) push(s, p.observed_percent, p.predicted_percent, NAN, NAN);
      if (!s.x.empty()) f.series.push_back(std::move(s));
    }
  }
  return f;
}

bool has_parity(const ReportData& data) {
  for (const auto& f : data.fits)
    if (!f.parity.empty()) return true;
  return false;
}

}  // namespace

bool Figure::empty() const {
  for (const auto& s : series)
    for (std::size_t i = 0; i < s.x.size(); ++i)
      if (std::isfinite(s.x[i]) && std::isfinite(s.y[i])) return false;
  return true;
}

std::vector<Figure> build_figures(const ReportData& data) {
  std::vector<Figure> out;
  for (const auto& d : data.designs) out.push_back(passing_figure(data, d));
  for (const auto& d : data.designs) out.push_back(along_deck_figure(d));
  for (const auto& d : data.designs) out.push_back(probability_figure(data, d));
  for (const auto& d : data.designs) out.push_back(histogram_figure(d));
  out.push_back(partition_figure(data));
  if (has_parity(data)) out.push_back(parity_figure(data));
  // Two designs with names that differ only in punctuation would share a slug: number the repeats.
  for (std::size_t i = 0; i < out.size(); ++i) {
    int repeat = 1;
    for (std::size_t j = 0; j < i; ++j)
      if (out[j].id == out[i].id) ++repeat;
    if (repeat > 1) out[i].id += "-" + std::to_string(repeat);
  }
  return out;
}

namespace {

std::string csv_field(const std::string& s) {
  if (s.find_first_of(",\"\n\r") == std::string::npos) return s;
  std::string q = "\"";
  for (char c : s) q += c == '"' ? std::string("\"\"") : std::string(1, c);
  return q + "\"";
}

std::string csv_number(double x) {
  if (!std::isfinite(x)) return "";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.10g", x);
  return buf;
}

}  // namespace

void write_csv(const Figure& f, std::ostream& out) {
  out << "series," << csv_field(f.x_label) << "," << csv_field(f.y_label) << ","
      << csv_field(f.y_label + " low") << "," << csv_field(f.y_label + " high") << "\n";
  for (const auto& s : f.series) {
    for (std::size_t i = 0; i < s.x.size(); ++i) {
      out << csv_field(s.title) << "," << csv_number(s.x[i]) << "," << csv_number(s.y[i]) << ","
          << csv_number(i < s.y_low.size() ? s.y_low[i] : NAN) << ","
          << csv_number(i < s.y_high.size() ? s.y_high[i] : NAN) << "\n";
    }
  }
}

std::string slug(const std::string& text) {
  std::string s;
  for (unsigned char c : text) {
    if (std::isalnum(c)) {
      s += static_cast<char>(std::tolower(c));
    } else if (!s.empty() && s.back() != '-') {
      s += '-';
    }
  }
  while (!s.empty() && s.back() == '-') s.pop_back();
  return s.empty() ? "design" : s;
}

}  // namespace sift::report
