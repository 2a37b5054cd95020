// Data gathering of `sift report`: numbers from synthetic run files whose truth is known, fit files
// (well-formed and broken), and the figure specifications built from them.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "sift/core/errors.hpp"
#include "sift/io/run_file.hpp"
#include "sift/report/data.hpp"
#include "sift/report/figures.hpp"
#include "synthetic_run.hpp"

namespace {

namespace fs = std::filesystem;
using namespace sift;
using nlohmann::json;

class ReportData : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = fs::temp_directory_path() / ("sift_report_data_" + std::to_string(::getpid()));
    fs::create_directories(dir_);
    for (const auto& d : sift::testing::synthetic_designs())
      sift::testing::write_synthetic_run((dir_ / (d.name + ".h5")).string(), d, 400, 11);
  }
  static void TearDownTestSuite() { fs::remove_all(dir_); }
  static std::string run(const std::string& name) { return (dir_ / (name + ".h5")).string(); }
  static std::string write(const std::string& name, const std::string& text) {
    std::ofstream(dir_ / name) << text;
    return (dir_ / name).string();
  }
  static fs::path dir_;
};
fs::path ReportData::dir_;

json geometric_fit() {
  return {
      {"model", "geometric-constant"},
      {"sift_version", "0.1.0"},
      {"parameters",
       {{"attempts_per_m",
         {{"value", 80.0}, {"std_error", 2.0}, {"ci_low", 76.0}, {"ci_high", 84.0}, {"unit", "1/m"}}}}},
      {"confidence", 0.95},
      {"r2", 0.97},
      {"rmse_percentage_points", 3.1},
      {"aic", -12.5},
      {"n_points", 9},
      {"dof", 8},
      {"identifiable", true},
      {"terms", {"overall"}},
      {"leave_one_out",
       {{{"design", "square"},
         {"rmse_percentage_points", 4.0},
         {"per_class", {{{"diameter_mm", 1.5}, {"observed_percent", 88.0}, {"predicted_percent", 85.0}}}}}}},
      {"data",
       {{{"design", "square"},
         {"fitted_per_class",
          {{{"diameter_mm", 1.5}, {"observed_percent", 88.0}, {"predicted_percent", 86.0}},
           {{"diameter_mm", 2.0}, {"observed_percent", 70.0}, {"predicted_percent", nullptr}}}}}}}};
}

TEST_F(ReportData, PassingAndIntervalsFromCounts) {
  const auto r = report::gather_design(core::read_run(run("square")), run("square"), {});
  EXPECT_EQ(r.name, "square");
  ASSERT_EQ(r.classes.size(), 4u);
  EXPECT_EQ(r.segments, 6);
  for (const auto& c : r.classes) {
    EXPECT_DOUBLE_EQ(c.fed_count, 400.0);
    EXPECT_NEAR(c.percent_passing, 100.0 * c.passed_count / c.fed_count, 1e-9);
    const auto w = core::wilson_interval(static_cast<std::int64_t>(c.passed_count), 400);
    EXPECT_NEAR(c.percent_ci.low, 100.0 * w.low, 1e-9);
    EXPECT_NEAR(c.percent_ci.high, 100.0 * w.high, 1e-9);
    EXPECT_NEAR(c.partition_to_oversize + c.percent_passing / 100.0, 1.0, 1e-12);
    EXPECT_NEAR(c.partition_ci.low, 1.0 - w.high, 1e-12);
    ASSERT_EQ(c.along_deck_percent.size(), 6u);
    double sum = 0;
    for (std::size_t k = 0; k < 6; ++k) {
      sum += c.along_deck_percent[k];
      EXPECT_LE(c.along_deck_ci[k].low, c.along_deck_percent[k] + 1e-9);
      EXPECT_GE(c.along_deck_ci[k].high, c.along_deck_percent[k] - 1e-9);
    }
    EXPECT_NEAR(sum, c.percent_passing, 1e-9);
  }
  // 4 mm cannot pass a 3.5 mm square hole; the fines pass more than the near-mesh.
  EXPECT_EQ(r.classes[3].passed_count, 0.0);
  EXPECT_GT(r.classes[0].percent_passing, r.classes[1].percent_passing);
  EXPECT_GT(r.classes[1].percent_passing, r.classes[2].percent_passing);
  // Expected passing 89, 71, 42, 0 %: d50 lies between 2.0 and 2.5 mm.
  EXPECT_GT(r.partition.d50, 2.0e-3);
  EXPECT_LT(r.partition.d50, 2.5e-3);
  EXPECT_TRUE(std::isfinite(r.partition.ep));
  EXPECT_NE(r.case_toml.find("aperture_x_mm"), std::string::npos);
  EXPECT_EQ(r.seed, 11u);
}

TEST_F(ReportData, AttemptStatisticsMatchTheSyntheticLaw) {
  const auto run_data = core::read_run(run("slot-along"));
  const auto r = report::gather_design(run_data, run("slot-along"), {});
  for (std::size_t i = 0; i < 3; ++i) {
    const auto& c = r.classes[i];
    const double truth = sift::testing::synthetic_p(run_data.config, c.diameter);
    ASSERT_GT(c.attempts, 0);
    EXPECT_NEAR(c.p_attempt, static_cast<double>(c.passes) / static_cast<double>(c.attempts), 1e-12);
    // Thousands of attempts: the estimate is within 4 standard errors of the probability drawn with.
    EXPECT_NEAR(c.p_attempt, truth, 4.0 * std::sqrt(truth * (1 - truth) / static_cast<double>(c.attempts)));
    EXPECT_LT(c.p_ci_low, c.p_attempt);
    EXPECT_GT(c.p_ci_high, c.p_attempt);
    std::int64_t passed = 0;
    for (auto n : c.attempts_to_pass_histogram) passed += n;
    EXPECT_EQ(static_cast<double>(passed), c.passed_count);
  }
}

TEST_F(ReportData, FitFileParsedAndEvaluatedOnEachDesign) {
  const auto fit = report::parse_fit(geometric_fit().dump(), "fit-a.json");
  EXPECT_EQ(fit.model, "geometric-constant");
  ASSERT_EQ(fit.parameters.size(), 1u);
  EXPECT_EQ(fit.parameters[0].name, "attempts_per_m");
  EXPECT_DOUBLE_EQ(fit.parameters[0].ci_high, 84.0);
  EXPECT_EQ(fit.theta, std::vector<double>{80.0});
  EXPECT_EQ(fit.dof, 8);
  EXPECT_EQ(fit.sift_version, "0.1.0");
  ASSERT_EQ(fit.leave_one_out.size(), 1u);
  EXPECT_DOUBLE_EQ(fit.leave_one_out[0].rmse_percentage_points, 4.0);
  // One in-sample point (the null prediction is dropped) and one held out.
  ASSERT_EQ(fit.parity.size(), 2u);
  EXPECT_FALSE(fit.parity[0].held_out);
  EXPECT_TRUE(fit.parity[1].held_out);
  EXPECT_NEAR(fit.parity[0].diameter, 1.5e-3, 1e-15);

  const auto run_data = core::read_run(run("slot-across"));
  const auto r = report::gather_design(run_data, run("slot-across"), {fit});
  ASSERT_EQ(r.models.size(), 1u);
  const auto direct = fit.entry.predict(r.design, r.feed, fit.theta, r.segments);
  ASSERT_EQ(r.models[0].percent_passing.size(), r.classes.size());
  for (std::size_t i = 0; i < r.classes.size(); ++i)
    EXPECT_NEAR(r.models[0].percent_passing[i], 100.0 * direct.classes[i].fraction_passing, 1e-12);
  EXPECT_GT(r.models[0].percent_passing[0], r.models[0].percent_passing[2]);
}

TEST_F(ReportData, FitDomainReadForThePage) {
  json f = geometric_fit();
  EXPECT_TRUE(report::parse_fit(f.dump(), "fit-a.json").domain.empty());  // a fit from before domains
  f["domain"] = {
      {"designs", {"square"}},
      {"variables",
       {{"feed.rate_per_width_kg_s_m",
         {{"unit", "kg/(s m)"}, {"min", 2.3}, {"max", 2.3}, {"values", {2.3}}, {"represented", false}}}}},
      {"d_over_a_min", 0.29},
      {"d_over_a_max", 0.93}};
  const auto fit = report::parse_fit(f.dump(), "fit-a.json");
  ASSERT_EQ(fit.domain.variables.size(), 1u);
  EXPECT_FALSE(fit.domain.variables[0].represented);
  EXPECT_DOUBLE_EQ(fit.domain.d_over_a_max, 0.93);
}

TEST_F(ReportData, EachDesignCheckedAgainstTheFitsDomain) {
  // A fit calibrated on the square deck alone (a_x = 3.5 mm): the slot across the flow (a_x = 7 mm) lies
  // outside it by 3.5 mm, the square itself inside.
  json f = geometric_fit();
  f["domain"] = {{"designs", {"square"}},
                 {"variables",
                  {{"deck.aperture_x_mm",
                    {{"unit", "mm"}, {"min", 3.5}, {"max", 3.5}, {"values", {3.5}}, {"represented", true}}}}},
                 {"d_over_a_min", 0.0},
                 {"d_over_a_max", 1.0}};
  const auto fit = report::parse_fit(f.dump(), "fit-a.json");
  const auto across = report::gather_design(core::read_run(run("slot-across")), run("slot-across"), {fit});
  ASSERT_TRUE(across.models[0].domain.has_value());
  EXPECT_EQ(across.models[0].domain->status, "outside");
  ASSERT_EQ(across.models[0].domain->variables.size(), 1u);
  EXPECT_NEAR(across.models[0].domain->variables[0].excess, 3.5, 1e-9);
  const auto square = report::gather_design(core::read_run(run("square")), run("square"), {fit});
  EXPECT_EQ(square.models[0].domain->status, "inside");
  // Without a domain in the fit file there is nothing to say.
  const auto old = report::parse_fit(geometric_fit().dump(), "fit-a.json");
  EXPECT_FALSE(report::gather_design(core::read_run(run("square")), run("square"), {old}).models[0].domain);
}

TEST_F(ReportData, UndeterminedParametersFlaggedFromTheNumbersOfOldFitFiles) {
  // A fit file written before the flags existed (no "flags" key), with the committed geometric-depth
  // fit's numbers: the report judges them itself (calibration::assess_parameter).
  json f = geometric_fit();
  f["model"] = "geometric-depth";
  f["parameters"] = {
      {"attempts_per_m", {{"value", 375.1}, {"std_error", 6297}, {"ci_low", 6.75e-13}, {"ci_high", 2.08e17}}},
      {"depth_sensitivity", {{"value", 0.0}, {"std_error", 38.98}, {"ci_low", -78.8}, {"ci_high", 78.8}}}};
  const auto fit = report::parse_fit(f.dump(), "fit-old.json");
  ASSERT_EQ(fit.parameters.size(), 2u);
  for (const auto& p : fit.parameters) EXPECT_FALSE(p.flags.empty()) << p.name;
  // The well-determined geometric-constant fit of geometric_fit(): no flag.
  EXPECT_TRUE(report::parse_fit(geometric_fit().dump(), "fit-a.json").parameters[0].flags.empty());
}

TEST_F(ReportData, BrokenFitFilesAreInputErrorsNamingThem) {
  auto expect_input_error = [](const std::string& text, const std::string& mention) {
    try {
      report::parse_fit(text, "broken.json");
      ADD_FAILURE() << "accepted: " << text;
    } catch (const core::InputError& e) {
      EXPECT_NE(std::string(e.what()).find(mention), std::string::npos) << e.what();
    }
  };
  expect_input_error("{not json", "broken.json");
  json j = geometric_fit();
  j["model"] = "no-such-model";
  expect_input_error(j.dump(), "no-such-model");
  j = geometric_fit();
  j["parameters"] = json::object();
  expect_input_error(j.dump(), "attempts_per_m");
  j = geometric_fit();
  j["parameters"]["attempts_per_m"]["value"] = -5.0;  // outside the parameter's bounds
  expect_input_error(j.dump(), "attempts_per_m");
  j = geometric_fit();
  j["leave_one_out"] = "all";
  expect_input_error(j.dump(), "leave_one_out");
}

TEST_F(ReportData, UnreadableFilesNameThemselves) {
  const std::string garbage = write("garbage.h5", "this is not an HDF5 file");
  const std::string missing = (dir_ / "missing.h5").string();
  for (const auto& p : {garbage, missing}) {
    try {
      report::load_report_data({run("square"), p}, {});
      ADD_FAILURE() << p;
    } catch (const core::InputError& e) {
      EXPECT_NE(std::string(e.what()).find(p), std::string::npos) << e.what();
    }
  }
  const std::string missing_fit = (dir_ / "missing-fit.json").string();
  try {
    report::load_report_data({run("square")}, {missing_fit});
    ADD_FAILURE();
  } catch (const core::InputError& e) {
    EXPECT_NE(std::string(e.what()).find(missing_fit), std::string::npos) << e.what();
  }
  EXPECT_THROW(report::load_report_data({}, {}), core::InputError);
}

const report::Figure& by_id(const std::vector<report::Figure>& figures, const std::string& id) {
  for (const auto& f : figures)
    if (f.id == id) return f;
  ADD_FAILURE() << "no figure " << id;
  return figures.front();
}

TEST_F(ReportData, FiguresCoverEveryDesignAndAreNonEmpty) {
  const std::string fit_path = write("fit.json", geometric_fit().dump());
  const auto data =
      report::load_report_data({run("square"), run("slot-along"), run("slot-across")}, {fit_path});
  const auto figures = report::build_figures(data);
  // One overlay per quantity (passing, p per attempt, along-deck of the one near-mesh class 2.5 mm,
  // attempts per metre, partition, parity), and per design passing, p, along-deck and attempt histogram.
  ASSERT_EQ(figures.size(), 6u + 4u * 3u);
  int details = 0;
  for (const auto& f : figures) {
    details += f.detail ? 1 : 0;
    EXPECT_FALSE(f.empty()) << f.id;
    EXPECT_NE(f.x_label.find('('), std::string::npos) << f.id << ": no unit on " << f.x_label;
    EXPECT_NE(f.y_label.find('('), std::string::npos) << f.id << ": no unit on " << f.y_label;
    EXPECT_NE(f.key.find("outside"), std::string::npos) << f.id << ": a key inside the plot hides data";
    ASSERT_TRUE(f.x_range && f.y_range) << f.id;
    for (std::size_t j = 0; j < f.series.size(); ++j) {
      const auto& a = f.series[j];
      // The axes hold every point and every interval end: nothing is drawn off the plot.
      for (std::size_t i = 0; i < a.x.size(); ++i) {
        if (!std::isfinite(a.x[i]) || !std::isfinite(a.y[i])) continue;
        EXPECT_TRUE(a.x[i] >= f.x_range->first && a.x[i] <= f.x_range->second) << f.id << " x " << a.x[i];
        for (double y :
             {a.y[i], i < a.y_low.size() ? a.y_low[i] : NAN, i < a.y_high.size() ? a.y_high[i] : NAN})
          if (std::isfinite(y)) {
            EXPECT_TRUE(y >= f.y_range->first && y <= f.y_range->second) << f.id << " y " << y;
          }
      }
      for (std::size_t k = 0; k < j; ++k) {
        const auto& b = f.series[k];
        // In grey print a series must differ from every other in marker or dash, not only colour.
        EXPECT_TRUE(a.point != b.point || a.dash != b.dash || a.kind != b.kind) << f.id << ": " << a.title;
      }
    }
    for (std::size_t k = 0; k < figures.size(); ++k) {
      if (&figures[k] != &f) {
        EXPECT_NE(figures[k].id, f.id);
      }
    }
  }
  EXPECT_EQ(details, 4 * 3) << "the per-design figures are the collapsed ones";
  EXPECT_EQ(figures.front().id, "passing");
  EXPECT_EQ(figures.back().id, "parity");
  EXPECT_TRUE(by_id(figures, "partition").log_x);  // partition curve on a log size axis
  // The passing overlay: every design's DEM with intervals, and the recommended model's lines.
  const auto& passing = figures.front();
  ASSERT_EQ(passing.series.size(), 2u * 3u);
  EXPECT_EQ(passing.series[0].kind, report::SeriesKind::kErrorBars);
  EXPECT_EQ(passing.series[0].y_low.size(), passing.series[0].y.size());
  EXPECT_NE(passing.series[3].title.find("geometric-constant"), std::string::npos);
  EXPECT_EQ(passing.series[3].kind, report::SeriesKind::kLines);
  // p per attempt over every design, with Gaudin's (1 - d/a)^2 for reference.
  const auto& p = by_id(figures, "p-attempt");
  ASSERT_EQ(p.series.size(), 4u);
  const auto& gaudin = p.series.back();
  for (std::size_t i = 0; i < gaudin.x.size(); ++i)
    EXPECT_NEAR(gaudin.y[i], (1 - gaudin.x[i]) * (1 - gaudin.x[i]), 1e-12);
  EXPECT_EQ(gaudin.x.back(), 1.0);
  // Per design: DEM, the design's own geometric law, and the fitted model's (geometric: the same curve).
  const auto& ps = by_id(figures, "p-attempt-square");
  ASSERT_EQ(ps.series.size(), 3u);
  const auto& s = data.designs[0].design;
  const double a = report::limiting_aperture(s), x0 = ps.series[1].x.front();
  EXPECT_NEAR(ps.series[1].y.front(),
              (s.aperture_x - x0 * a) * (s.aperture_y - x0 * a) / (s.pitch_x() * s.pitch_y()), 1e-12);
  // The near-mesh along-deck overlay: the one class 2.5 mm (d/a = 0.71 on every design), three designs.
  EXPECT_EQ(by_id(figures, "along-deck-2-5mm").series.size(), 3u);
  // The geometric law against the histogram: its first bin is N p.
  const auto& h = by_id(figures, "attempts-square");
  ASSERT_GE(h.series.size(), 2u);
  const auto& c0 = data.designs[0].classes[0];
  EXPECT_NEAR(h.series[1].y.front(), c0.passed_count / c0.mean_attempts_to_pass, 1e-9);

  // Without fits there is no parity plot and no per-design figure of the models.
  const auto bare = report::build_figures(report::load_report_data({run("square")}, {}));
  EXPECT_EQ(bare.size(), 8u);
}

TEST_F(ReportData, NoModelCurveTakesTheReferenceStyle) {
  // Enough fits for the styles to cycle past the reference's (the renderer's tables have 8 entries).
  std::vector<std::string> fits;
  for (int k = 0; k < 16; ++k)
    fits.push_back(write("fit" + std::to_string(k) + ".json", geometric_fit().dump()));
  const auto figures = report::build_figures(report::load_report_data({run("square")}, fits));
  const auto& p = by_id(figures, "p-attempt-square");
  ASSERT_EQ(p.series.size(), 2u + 16u);
  const auto& ref = p.series[1];
  ASSERT_EQ(ref.title, "geometric (Gaudin)");
  for (std::size_t j = 2; j < p.series.size(); ++j)
    EXPECT_FALSE(p.series[j].color % 8 == ref.color % 8 && p.series[j].dash % 8 == ref.dash % 8)
        << p.series[j].title << " drawn as the reference";
}

TEST(ReportFigures, RangesHoldEveryIntervalEnd) {
  // The fault of the old p-per-attempt figure: a range set from the open area, p = 0.48 above it.
  report::Figure f;
  f.y_range = {{0.0, 0.3}};
  report::Series s;
  s.kind = report::SeriesKind::kErrorBars;
  s.x = {0.3, 0.9};
  s.y = {0.48, 0.01};
  s.y_low = {0.46, -0.002};
  s.y_high = {0.50, 0.02};
  f.series.push_back(s);
  report::contain_data(f);
  ASSERT_TRUE(f.x_range);
  EXPECT_GT(f.y_range->second, 0.50);
  EXPECT_LT(f.y_range->first, -0.002);
  EXPECT_LT(f.x_range->first, 0.3);
  EXPECT_GT(f.x_range->second, 0.9);
  EXPECT_EQ(f.marker_count(), 2u);
  // A log axis: the margin is a factor, and values that cannot be drawn there do not count.
  report::Figure g;
  g.log_y = true;
  s.y = {10, 1000};
  s.y_low = {0, 900};
  s.y_high = {20, 1100};
  g.series.push_back(s);
  report::contain_data(g);
  EXPECT_GT(g.y_range->first, 0.0);
  EXPECT_LT(g.y_range->first, 10.0);
  EXPECT_GT(g.y_range->second, 1100.0);
}

TEST_F(ReportData, ModelsRankedByLeaveOneDesignOut) {
  auto worse = geometric_fit();
  worse["aic"] = -100.0;  // better by AIC, worse held out: prediction decides
  worse["leave_one_out"][0]["per_class"][0]["predicted_percent"] = 80.0;
  worse["model"] = "exponent-constant";
  worse["parameters"]["exponent"] = {{"value", 2.0}};
  const auto data = report::load_report_data(
      {run("square")}, {write("worse.json", worse.dump()), write("better.json", geometric_fit().dump())});
  ASSERT_EQ(data.fits.size(), 2u);
  EXPECT_NEAR(data.fits[1].loo_rmse_percentage_points, 3.0, 1e-12);  // 85 against 88
  EXPECT_EQ(data.fits[1].loo_points, 1);
  EXPECT_NEAR(data.fits[0].loo_max_error_percentage_points, 8.0, 1e-12);
  EXPECT_EQ(report::rank_fits(data), (std::vector<std::size_t>{1, 0}));
  // Without held-out results AIC decides.
  auto a = geometric_fit(), b = worse;
  a.erase("leave_one_out");
  b.erase("leave_one_out");
  const auto by_aic =
      report::load_report_data({run("square")}, {write("a.json", a.dump()), write("b.json", b.dump())});
  EXPECT_EQ(report::rank_fits(by_aic), (std::vector<std::size_t>{1, 0}));
  EXPECT_EQ(report::near_mesh_diameters(data).size(), 1u);  // 2.5 mm on a 3.5 mm aperture
}

TEST(ReportCsv, QuotesAndEmptyCells) {
  report::Figure f;
  f.x_label = "d (mm)";
  f.y_label = "passing, per class (%)";
  report::Series s;
  s.title = "a \"b\"";
  s.kind = report::SeriesKind::kErrorBars;
  s.x = {1.5, 2.0};
  s.y = {90, 70};
  s.y_low = {85, NAN};
  s.y_high = {95, NAN};
  f.series.push_back(s);
  std::ostringstream out;
  report::write_csv(f, out);
  EXPECT_EQ(out.str(),
            "series,d (mm),\"passing, per class (%)\",\"passing, per class (%) low\",\"passing, per class "
            "(%) high\"\n"
            "\"a \"\"b\"\"\",1.5,90,85,95\n\"a \"\"b\"\"\",2,70,,\n");
  EXPECT_EQ(report::slug("Slot along (3:1)"), "slot-along-3-1");
  EXPECT_EQ(report::slug("***"), "design");
}

}  // namespace
