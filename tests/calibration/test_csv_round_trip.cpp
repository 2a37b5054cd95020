// The measured-data CSV is lossless for what the models read: for every model of the registry, a noise-free
// prediction on the study's designs (data/cases: base and the aperture-shape series) written as CSV, read
// back and fitted, gives back the parameters it was made with. The original ten columns alone do not (the
// feed zone, and with it where the attempts start, is lost).
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "sift/calibration/data_set.hpp"
#include "sift/calibration/fit.hpp"
#include "sift/io/case.hpp"
#include "sift/io/measured_csv.hpp"
#include "sift/process_models/registry.hpp"

namespace cal = sift::calibration;
namespace core = sift::core;
namespace pm = sift::process_models;
namespace fs = std::filesystem;

namespace {

const std::vector<std::string> kCaseNames = {"base",       "series_ax7",    "series_ax10p5", "series_ax14",
                                             "series_ay7", "series_ay10p5", "series_ay14"};

std::string case_path(const std::string& name) {
  return std::string(SIFT_SOURCE_DIR) + "/data/cases/" + name + ".toml";
}

const std::vector<core::Case>& study_cases() {
  static const std::vector<core::Case> cases = [] {
    std::vector<core::Case> out;
    for (const auto& n : kCaseNames) out.push_back(core::load_case(case_path(n)));
    return out;
  }();
  return cases;
}

/// The operating-space study's cases (data/cases/operating) a model of how the screen is run needs beside
/// the aperture-shape series, which is run one way: a model with a bed_friction parameter (shape-conveyed)
/// is identifiable from six of them spread over the four decks; the response surface, whose eleven terms
/// that move a whole design's hazard (rate, open area, two slot terms and their throw slopes, five
/// operating slopes) the shape series spans only three of, from twelve (with the six the fit is not
/// identifiable: chi2 0 at other parameters). Other models get none.
std::vector<core::Case> operating_cases(const pm::ModelEntry& m) {
  std::vector<const char*> names;
  for (const auto& p : m.parameters) {
    if (p.name == "bed_friction")
      names = {"op02_sq5p5", "os01_ay7", "os03_ax7", "os04_sq5p5", "os05_base", "os16_ax7"};
    if (p.name == "rate_per_ln_throw")
      names = {"op02_sq5p5", "os01_ay7",   "os03_ax7", "os04_sq5p5", "os05_base",  "os16_ax7",
               "os06_ax7",   "os07_sq5p5", "os08_ay7", "os10_base",  "os12_sq5p5", "os13_base"};
  }
  std::vector<core::Case> out;
  for (const char* n : names)
    out.push_back(core::load_case(std::string(SIFT_SOURCE_DIR) + "/data/cases/operating/" + n + ".toml"));
  return out;
}

/// Parameters away from the defaults (the solver's start), inside the bounds: a rate 1.95 times its default
/// (150 /m -> 292.5 /m), any other parameter a quarter of the way from its default to its upper bound.
std::vector<double> truth_of(const pm::ModelEntry& m) {
  std::vector<double> t;
  for (const auto& p : m.parameters) {
    const double v =
        p.log_scale ? 1.95 * p.default_value : p.default_value + 0.25 * (p.upper - p.default_value);
    t.push_back(std::clamp(v, p.lower, p.upper));
    // A bed ratio rising steeply with d (the rule above gives a slope of +5) saturates p at 1 over most
    // classes, where min(1, .) has a kink and the along-deck fit loses its way to the optimum. The bed
    // lowers near-mesh p in the DEM (docs/study-aperture-shape.md): a falling ratio is the case to check.
    if (p.name == "bed_ratio_slope") t.back() = -1.5;
    // A pressing load at its upper bound presses nothing (nothing to recover); the DEM's beds say 4-8
    // kg/m2 (docs/study-operating-space.md, "p along the deck").
    if (p.name == "pressing_load") t.back() = 8.0;
    // The rule's 0.725 foreshortens the 3.5 mm hole of a 15 degree deck to exactly 3.25 mm as a landing
    // sees it, where that class's p has its kink (f^k has an infinite slope at f = 0 for k < 1); the
    // DEM's fits give 0.14-0.55.
    if (p.name == "approach_per_incline") t.back() = 0.5;
  }
  return t;
}

constexpr double kFed = 1e6;  // particles per class behind the counts

std::string predicted_csv(const pm::ModelEntry& m, const std::vector<double>& theta, bool operating = false) {
  std::vector<core::MeasuredDesign> designs;
  std::vector<core::Case> cases = study_cases();
  if (operating) {
    const auto more = operating_cases(m);
    cases.insert(cases.end(), more.begin(), more.end());
  }
  for (const auto& c : cases)
    designs.push_back(
        core::measured_from_prediction(m.predict(c.design, c.feed, theta, c.run.segments), c.feed, kFed));
  return core::format_measured_csv(designs);
}

std::vector<cal::DesignData> read_back(const std::string& text) {
  std::vector<cal::DesignData> out;
  for (const auto& m : core::parse_measured_csv(text, "round-trip.csv"))
    out.push_back(cal::from_measured(m, "round-trip.csv"));
  return out;
}

/// The original format: the first ten columns of every line.
std::string ten_columns(const std::string& text) {
  std::istringstream in(text);
  std::string line, out;
  while (std::getline(in, line)) {
    std::size_t cut = 0;
    for (int k = 0; k < 10 && cut != std::string::npos; ++k) cut = line.find(',', cut + (k > 0));
    out += line.substr(0, cut) + "\n";
  }
  return out;
}

void expect_rel(double got, double want, double tol, const std::string& what) {
  EXPECT_LE(std::abs(got - want), tol * std::max(std::abs(want), 1e-300))
      << what << ": " << got << " vs " << want;
}

class EveryModel : public ::testing::TestWithParam<std::string> {};

std::vector<std::string> model_names() {
  std::vector<std::string> names;
  for (const auto& m : pm::model_registry()) names.push_back(m.name);
  return names;
}

}  // namespace

TEST(CsvRoundTrip, TheRegistryAndTheCasesAreThere) {
  EXPECT_GE(model_names().size(), 10u);
  ASSERT_EQ(study_cases().size(), 7u);
  for (const auto& c : study_cases()) EXPECT_EQ(c.run.segments, 10);
}

TEST_P(EveryModel, WhatThePredictionReadsSurvivesTheCsv) {
  const auto model = pm::find_model(GetParam());
  const auto theta = truth_of(model);
  const auto data = read_back(predicted_csv(model, theta));
  ASSERT_EQ(data.size(), study_cases().size());
  for (std::size_t j = 0; j < data.size(); ++j) {
    const core::Case& c = study_cases()[j];
    const cal::DesignData& d = data[j];
    SCOPED_TRACE(d.name);
    EXPECT_EQ(d.name, c.design.name);
    EXPECT_EQ(d.segments, c.run.segments);
    const auto &a = d.design, &b = c.design;
    for (auto [got, want, what] : {std::tuple{a.aperture_x, b.aperture_x, "aperture_x"},
                                   {a.aperture_y, b.aperture_y, "aperture_y"},
                                   {a.bar_x, b.bar_x, "bar_x"},
                                   {a.bar_y, b.bar_y, "bar_y"},
                                   {a.length, b.length, "length"},
                                   {a.width, b.width, "width"},
                                   {a.thickness, b.thickness, "thickness"},
                                   {a.incline_rad, b.incline_rad, "incline"},
                                   {a.amplitude, b.amplitude, "amplitude"},
                                   {a.frequency_hz, b.frequency_hz, "frequency"},
                                   {a.vibration_angle_rad, b.vibration_angle_rad, "vibration angle"},
                                   {d.feed.mass_rate_kg_s, c.feed.mass_rate_kg_s, "feed rate"},
                                   {d.feed.zone_length, c.feed.zone_length, "zone length"}})
      expect_rel(got, want, 1e-15, what);
    EXPECT_EQ(d.feed.zone_start, c.feed.zone_start);
    ASSERT_EQ(d.feed.classes.size(), c.feed.classes.size());
    for (std::size_t i = 0; i < c.feed.classes.size(); ++i) {
      expect_rel(d.feed.classes[i].diameter, c.feed.classes[i].diameter, 1e-15, "diameter");
      expect_rel(d.feed.classes[i].mass_fraction, c.feed.classes[i].mass_fraction, 1e-15, "mass fraction");
    }
    // The model predicts the same from what was read back as from the case.
    const auto from_case = model.predict(c.design, c.feed, theta, c.run.segments);
    const auto from_csv = model.predict(d.design, d.feed, theta, d.segments);
    ASSERT_EQ(d.observed.classes.size(), from_case.classes.size());
    for (std::size_t i = 0; i < from_case.classes.size(); ++i) {
      const auto &p = from_case.classes[i], &q = from_csv.classes[i], &o = d.observed.classes[i];
      EXPECT_NEAR(q.fraction_passing, p.fraction_passing, 1e-13);
      EXPECT_NEAR(o.fraction_passing, p.fraction_passing, 1e-15);
      EXPECT_EQ(o.fed_count, kFed);
      ASSERT_EQ(o.along_deck_fraction.size(), p.along_deck_fraction.size());
      for (std::size_t s = 0; s < p.along_deck_fraction.size(); ++s) {
        EXPECT_NEAR(q.along_deck_fraction[s], p.along_deck_fraction[s], 1e-13);
        // The writer rounds a segment's count to a whole one when it is within 1e-9 of it relative
        // (io/src/measured_csv.cpp, kCountTolerance: lab counts stay integers), which a class passing all
        // but 1e-9 of its feed in the first segment meets.
        EXPECT_NEAR(o.along_deck_fraction[s], p.along_deck_fraction[s], 2e-9);
      }
    }
  }
}

TEST_P(EveryModel, FitOfTheCsvRecoversTheParameters) {
  const auto model = pm::find_model(GetParam());
  const auto truth = truth_of(model);
  auto data = read_back(predicted_csv(model, truth, true));
  // The bed-* models split p into a single-particle law and a bed ratio, which passings alone cannot
  // tell apart: they are fitted with probe results beside them (a separate input, not a CSV column), here
  // noise-free probe points of the truth at every design.
  if (model.name.rfind("bed-", 0) == 0) {
    const std::size_t designs = data.size();
    for (std::size_t j = 0; j < designs; ++j) {
      cal::DesignData probe = data[j];
      probe.name += " (probe)";
      probe.observed.classes.clear();
      for (const auto& c : probe.feed.classes) {
        const double p = model.single_particle(probe.design, c.diameter, truth);
        if (p > 0) probe.probe.push_back({c.diameter, 1e6, p * 1e6, 1.0});
      }
      data.push_back(std::move(probe));
    }
  }
  for (const bool along_deck : {false, true}) {
    // Known limit: shape-conveyed's thirteen parameters from the 13 designs' overall passings alone (69
    // points) end in another basin (chi2 1.2e4 on noise-free data); with the along-deck passings (889
    // points) they are recovered to 1e-15. The DEM's attempt statistics, not more passings, are what pins
    // them in practice (test_joint_calibration).
    if (model.name == "shape-conveyed" && !along_deck) continue;
    SCOPED_TRACE(along_deck ? "overall and along-deck passings" : "overall passings");
    cal::FitOptions o;
    o.leave_one_out = false;
    o.terms.along_deck = along_deck;
    // The Levenberg-Marquardt polish beside BOBYQA's: with BOBYQA alone shape-conveyed's along-deck round
    // trip stops in a false minimum under some builds' rounding (chi2 3.3e5 in the sanitizer build, the
    // truth in Release) and the bed-* models' along-deck fits at chi2 ~ 1e7 in every build.
    o.solver.levenberg_marquardt = true;
    const auto fit = cal::fit_model(model, data, o);
    EXPECT_TRUE(fit.identifiable);
    for (std::size_t k = 0; k < truth.size(); ++k) {
      const auto& p = fit.parameters[k];
      expect_rel(p.value, truth[k], 1e-4, p.descriptor.name);
      std::printf(
          "  %-16s %-5s %-30s %.9g (truth %.9g, rel. error %.2e, std error %.2e), chi2 %.3g on %d dof\n",
          model.name.c_str(), along_deck ? "+deck" : "", p.descriptor.name.c_str(), p.value, truth[k],
          std::abs(p.value - truth[k]) / truth[k], p.std_error, fit.chi2, fit.dof);
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Registry, EveryModel, ::testing::ValuesIn(model_names()),
                         [](const ::testing::TestParamInfo<std::string>& info) {
                           std::string n = info.param;
                           std::replace(n.begin(), n.end(), '-', '_');
                           return n;
                         });

TEST(CsvRoundTrip, TheOriginalTenColumnsLoseTheFeedZone) {
  // What the issue reported: the feed point at the default 25 mm instead of the cases' 30 mm, the attempts
  // rate comes out biased (and the chi-square shows a misfit) although the data are exact.
  const auto model = pm::find_model("geometric-constant");
  const std::string full = predicted_csv(model, {292.5});
  const auto lossy = read_back(ten_columns(full));
  EXPECT_EQ(lossy[0].feed.zone_length, 0.05);
  cal::FitOptions o;
  o.leave_one_out = false;
  const auto fit = cal::fit_model(model, lossy, o);
  EXPECT_GT(std::abs(fit.parameters[0].value - 292.5) / 292.5, 1e-3) << fit.parameters[0].value;
  const auto exact = cal::fit_model(model, read_back(full), o);
  std::printf("  10 columns: %.6g /m (chi2 %.4g on %d dof); all columns: %.9g /m (chi2 %.3g)\n",
              fit.parameters[0].value, fit.chi2, fit.dof, exact.parameters[0].value, exact.chi2);
  expect_rel(exact.parameters[0].value, 292.5, 1e-4, "attempts_per_m");
}

namespace {

struct CliRun {
  int status;
  std::string out, err;
};

CliRun run_sift(const fs::path& dir, const std::string& args) {
  const auto out = dir / "stdout.txt", err = dir / "stderr.txt";
  const std::string cmd = std::string("\"") + SIFT_BINARY + "\" " + args + " > \"" + out.string() +
                          "\" 2> \"" + err.string() + "\"";
  const int raw = std::system(cmd.c_str());
  auto slurp = [](const fs::path& p) {
    std::ifstream in(p);
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
  };
  return {WIFEXITED(raw) ? WEXITSTATUS(raw) : -1, slurp(out), slurp(err)};
}

// Appended piece by piece: GCC 12 at -O3 reports a bogus -Wrestrict for `"x" + std::string&&` (GCC bug
// 105329), which -Werror builds (SIFT_WERROR) turn into an error.
std::string q(const fs::path& p) {
  std::string s = "\"";
  s += p.string();
  s += '"';
  return s;
}

}  // namespace

TEST(CsvRoundTrip, PredictWritesTheCsvThatFitReads) {
  const fs::path dir = fs::temp_directory_path() / ("sift_csv_round_trip_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const std::string predict = "predict --model geometric-constant --param attempts_per_m=292.5 ";
  // --json stays as it was; --csv only adds the file.
  const auto plain = run_sift(dir, predict + q(case_path("base")) + " --json");
  ASSERT_EQ(plain.status, 0) << plain.err;
  std::string fits;
  for (const auto& name : kCaseNames) {
    const auto r = run_sift(dir, predict + q(case_path(name)) + " --json --csv " + q(dir / (name + ".csv")));
    ASSERT_EQ(r.status, 0) << r.err;
    if (name == "base") {
      EXPECT_EQ(r.out, plain.out);
    }
    fits += ' ';
    fits += q(dir / (name + ".csv"));
  }
  const auto base = core::read_measured_csv((dir / "base.csv").string());
  ASSERT_EQ(base.size(), 1u);
  EXPECT_EQ(base[0].design.name, "base");
  EXPECT_EQ(base[0].segments, 10);
  EXPECT_EQ(base[0].feed.zone_length, 0.06);
  EXPECT_EQ(base[0].passing.classes[0].fed_count, 1e6);  // the default --csv-fed

  const auto fit =
      run_sift(dir, "fit" + fits + " --model geometric-constant --json -o " + q(dir / "fit.json"));
  ASSERT_EQ(fit.status, 0) << fit.err;
  const double value = nlohmann::json::parse(fit.out)["parameters"]["attempts_per_m"]["value"].get<double>();
  std::printf("  sift predict --csv | sift fit: attempts_per_m = %.9g (truth 292.5)\n", value);
  expect_rel(value, 292.5, 1e-4, "attempts_per_m");

  // A sweep writes one design per value; a bad --csv-fed is an input error.
  const auto sweep = run_sift(
      dir, predict + q(case_path("base")) + " --vary aperture_y_mm=3.5:7:3 --csv " + q(dir / "sweep.csv"));
  ASSERT_EQ(sweep.status, 0) << sweep.err;
  const auto swept = core::read_measured_csv((dir / "sweep.csv").string());
  ASSERT_EQ(swept.size(), 3u);
  EXPECT_EQ(swept[2].design.name, "base@aperture_y_mm=7");
  EXPECT_DOUBLE_EQ(swept[2].design.aperture_y, 7e-3);
  const auto bad =
      run_sift(dir, predict + q(case_path("base")) + " --csv " + q(dir / "x.csv") + " --csv-fed 0");
  EXPECT_EQ(bad.status, 2);
  EXPECT_NE(bad.err.find("--csv-fed"), std::string::npos) << bad.err;
  fs::remove_all(dir);
}

TEST(PredictDomain, TheStudysFitSaysWhereEachPredictionStands) {
  // A fit to the committed aperture-shape summaries (one feed, one stroke, one incline): the base case is
  // one of its designs; the base case at twice the feed and at 25 degrees is a variable its model has no
  // term for; an aperture beyond the series is outside (docs/models.md, "Domain of a fit").
  const fs::path dir = fs::temp_directory_path() / ("sift_predict_domain_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const fs::path s = fs::path(SIFT_SOURCE_DIR) / "data/studies/aperture-shape/summaries";
  std::string inputs;
  for (const char* n : {"base-seed1", "series_ay7-seed1", "series_ax7-seed1", "series_ay14-seed1"}) {
    inputs += ' ';
    inputs += q(s / (std::string(n) + ".json"));
  }
  const auto fit =
      run_sift(dir, "fit" + inputs + " --model shape-constant --no-leave-one-out -o " + q(dir / "f.json"));
  ASSERT_EQ(fit.status, 0) << fit.err;
  auto edited = [&](const std::string& from, const std::string& to, const std::string& name) {
    std::ifstream in(case_path("base"));
    std::stringstream ss;
    ss << in.rdbuf();
    std::string text = ss.str();
    const auto at = text.find(from);
    EXPECT_NE(at, std::string::npos) << from;
    text.replace(at, from.size(), to);
    std::ofstream(dir / name) << text;
    return q(dir / name);
  };
  auto status = [&](const std::string& case_arg) {
    const auto r = run_sift(dir, "predict " + q(dir / "f.json") + " " + case_arg + " --json");
    EXPECT_EQ(r.status, 0) << r.err;
    return nlohmann::json::parse(r.out)["domain"];
  };
  EXPECT_EQ(status(q(case_path("base")))["status"], "inside");
  const auto feed = status(edited("rate_kg_s = 0.15", "rate_kg_s = 0.30", "feed2.toml"));
  EXPECT_EQ(feed["status"], "not_represented");
  ASSERT_EQ(feed["variables"].size(), 1u);
  EXPECT_EQ(feed["variables"][0]["name"], "feed.rate_per_width_kg_s_m");
  EXPECT_EQ(status(edited("incline_deg = 15", "incline_deg = 25", "incline25.toml"))["status"],
            "not_represented");
  const auto wide = status(edited("aperture_y_mm = 3.5", "aperture_y_mm = 17.5", "ay17.toml"));
  EXPECT_EQ(wide["status"], "outside");
  EXPECT_NEAR(wide["variables"][0]["excess"].get<double>(), 3.5, 1e-9);  // beyond the 14 mm slot
  // The text says it where it is read, and the CSV carries it as a comment its reader skips.
  const auto text = run_sift(
      dir, "predict " + q(dir / "f.json") + " " + q(dir / "feed2.toml") + " --csv " + q(dir / "p.csv"));
  ASSERT_EQ(text.status, 0) << text.err;
  EXPECT_NE(text.out.find("NOT REPRESENTED"), std::string::npos) << text.out;
  std::ifstream csv(dir / "p.csv");
  std::string first;
  std::getline(csv, first);
  EXPECT_EQ(first.rfind("# domain of base: NOT REPRESENTED", 0), 0u) << first;
  EXPECT_EQ(core::read_measured_csv((dir / "p.csv").string()).size(), 1u);
  fs::remove_all(dir);
}
