// The domain of a fit and where a prediction lies against it (calibration/domain.hpp): the aperture-shape
// series at one feed, one stroke and one incline, as the committed study is, so that the issue's own
// examples (twice the feed, twice the amplitude, 25 degrees of incline) must come out "not represented".
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "sift/calibration/domain.hpp"
#include "sift/calibration/fit.hpp"
#include "sift/calibration/fit_file.hpp"
#include "sift/core/errors.hpp"
#include "synthetic.hpp"

namespace {

namespace cal = sift::calibration;
using sift::process_models::find_model;

struct Series {
  sift::process_models::ModelEntry model = find_model("shape-constant");
  std::vector<double> theta = model.defaults();
  std::vector<cal::DesignData> data =
      with_feed_rate(sift::testing::synthesize(model, theta, sift::testing::shape_series(), 3000, 6, 7));
  cal::FitDomain domain = cal::fit_domain(model, theta, data);

  // The study's load: 0.15 kg/s on 65 mm of width (2.31 kg/s/m) on every design.
  static std::vector<cal::DesignData> with_feed_rate(std::vector<cal::DesignData> d) {
    for (auto& x : d) {
      x.design.width = 0.065;
      x.feed.mass_rate_kg_s = 0.15;
    }
    return d;
  }
};

const cal::DomainVariable& var(const cal::FitDomain& d, const std::string& name) {
  const auto it =
      std::find_if(d.variables.begin(), d.variables.end(), [&](const auto& v) { return v.name == name; });
  EXPECT_NE(it, d.variables.end()) << name;
  return *it;
}

const cal::VariableCheck* flagged(const cal::DomainCheck& c, const std::string& name) {
  const auto it =
      std::find_if(c.variables.begin(), c.variables.end(), [&](const auto& v) { return v.name == name; });
  return it == c.variables.end() ? nullptr : &*it;
}

TEST(Domain, RangesAndTermsOfTheShapeSeries) {
  const Series s;
  ASSERT_EQ(s.domain.designs.size(), 7u);
  // a_y from 3.5 to 10.5 mm (3x along), a_x the same across; the feed, stroke and incline never varied.
  EXPECT_NEAR(var(s.domain, "deck.aperture_y_mm").min, 3.5, 1e-9);
  EXPECT_NEAR(var(s.domain, "deck.aperture_y_mm").max, 10.5, 1e-9);
  EXPECT_NEAR(var(s.domain, "deck.aperture_x_mm").max, 10.5, 1e-9);
  EXPECT_EQ(var(s.domain, "vibration.amplitude_mm").min, var(s.domain, "vibration.amplitude_mm").max);
  // shape-constant reads the apertures and the bars (open area), not the feed, stroke or incline.
  EXPECT_TRUE(var(s.domain, "deck.aperture_x_mm").represented);
  EXPECT_TRUE(var(s.domain, "deck.aperture_y_mm").represented);
  EXPECT_TRUE(var(s.domain, "deck.bar_y_mm").represented);
  EXPECT_FALSE(var(s.domain, "feed.rate_per_width_kg_s_m").represented);
  EXPECT_FALSE(var(s.domain, "vibration.amplitude_mm").represented);
  EXPECT_FALSE(var(s.domain, "deck.incline_deg").represented);
  // d/a = d / min(a_x, a_y) over the passable classes: every design has a 3.5 mm side, so 1 mm gives
  // 1/3.5 and the largest passable class, 3.25 mm, 3.25/3.5 (3.5 and 4 mm never pass a 3.5 mm side).
  EXPECT_NEAR(s.domain.d_over_a_min, 1.0 / 3.5, 1e-9);
  EXPECT_NEAR(s.domain.d_over_a_max, 3.25 / 3.5, 1e-9);
}

TEST(Domain, CalibrationDesignIsInsideAtDistanceZero) {
  const Series s;
  const auto c = cal::check_domain(s.domain, s.model, s.theta, s.data[3].design, s.data[3].feed, 6);
  EXPECT_EQ(c.status, "inside");
  EXPECT_TRUE(c.variables.empty());
  EXPECT_NEAR(var(s.domain, "feed.rate_per_width_kg_s_m").max, 0.15 / 0.065, 1e-9);
  EXPECT_NEAR(c.distance_spans, 0.0, 1e-12);
  for (const auto& k : c.classes) EXPECT_TRUE(k.inside);
}

TEST(Domain, OperatingVariablesWithoutATermAreNotRepresented) {
  const Series s;
  const auto base = s.data[0];
  auto check = [&](auto change) {
    auto d = base.design;
    auto f = base.feed;
    change(d, f);
    return cal::check_domain(s.domain, s.model, s.theta, d, f, 6);
  };
  const auto feed2 = check([](auto&, auto& f) { f.mass_rate_kg_s *= 2; });
  EXPECT_EQ(feed2.status, "not_represented");
  ASSERT_NE(flagged(feed2, "feed.rate_per_width_kg_s_m"), nullptr);
  EXPECT_EQ(flagged(feed2, "feed.rate_per_width_kg_s_m")->status, "not_represented");
  EXPECT_EQ(check([](auto& d, auto&) { d.amplitude *= 2; }).status, "not_represented");
  const auto incline = check([](auto& d, auto&) { d.incline_rad = 25 * M_PI / 180; });
  EXPECT_EQ(incline.status, "not_represented");
  EXPECT_NEAR(flagged(incline, "deck.incline_deg")->value, 25.0, 1e-9);
  // The same value as every calibration design is fine, whatever the model's terms.
  EXPECT_EQ(check([](auto&, auto&) {}).status, "inside");
}

TEST(Domain, ApertureBeyondTheSeriesIsOutsideByHowMuch) {
  const Series s;
  auto d = s.data[0].design;
  d.aperture_y = 14e-3;  // 3.5 mm beyond the 10.5 mm of the longest slot: half the span of 7 mm
  const auto c = cal::check_domain(s.domain, s.model, s.theta, d, s.data[0].feed, 6);
  EXPECT_EQ(c.status, "outside");
  const auto* v = flagged(c, "deck.aperture_y_mm");
  ASSERT_NE(v, nullptr);
  EXPECT_EQ(v->status, "outside");
  EXPECT_NEAR(v->excess, 3.5, 1e-9);
  EXPECT_NEAR(v->excess_spans, 0.5, 1e-9);
  EXPECT_GT(c.distance_spans, 0.4);
  // A class finer than any calibrated d/a: 0.5 mm on a 3.5 mm side is d/a 0.14 < 1/3.5.
  auto f = s.data[0].feed;
  f.classes.insert(f.classes.begin(), {0.5e-3, 0.01});
  const auto fine = cal::check_domain(s.domain, s.model, s.theta, s.data[0].design, f, 6);
  EXPECT_EQ(fine.status, "outside");
  EXPECT_FALSE(fine.classes[0].inside);
  EXPECT_TRUE(fine.classes[1].inside);
  EXPECT_FALSE(fine.classes.back().passable);  // 4 mm on a 3.5 mm side
}

TEST(Domain, FitCarriesItAndTheFitFileRoundTripsIt) {
  const Series s;
  cal::FitOptions o;
  o.leave_one_out = false;
  const auto fit = cal::fit_model(s.model, s.data, o);
  ASSERT_EQ(fit.domain.designs.size(), 7u);
  const auto text = cal::fit_file_json(fit, s.data).dump();
  const auto back = cal::parse_fit_json(text, "fit.json");
  ASSERT_EQ(back.domain.variables.size(), fit.domain.variables.size());
  for (std::size_t i = 0; i < back.domain.variables.size(); ++i) {
    EXPECT_EQ(back.domain.variables[i].name, fit.domain.variables[i].name);
    EXPECT_EQ(back.domain.variables[i].values, fit.domain.variables[i].values);
    EXPECT_EQ(back.domain.variables[i].represented, fit.domain.variables[i].represented);
  }
  EXPECT_DOUBLE_EQ(back.domain.d_over_a_max, fit.domain.d_over_a_max);
  // A malformed domain is an input error naming the key.
  auto j = nlohmann::json::parse(text);
  j["domain"]["variables"]["deck.aperture_x_mm"]["values"] = {1.0};
  try {
    cal::parse_fit_json(j.dump(), "fit.json");
    FAIL() << "accepted a domain with one value for seven designs";
  } catch (const sift::core::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("domain.variables.deck.aperture_x_mm.values"), std::string::npos)
        << e.what();
  }
}

}  // namespace
