// FIT.json and `sift passage --json` probe files are input: a number out of double's range, a value of the
// wrong JSON type and an inconsistent covariance, dof or confidence are each an InputError naming the file
// and the key (docs/testing.md, "Fuzzing": what the fuzzers found).
#include <gtest/gtest.h>

#include <functional>
#include <nlohmann/json.hpp>
#include <string>

#include "../common/case_toml.hpp"
#include "sift/calibration/data_set.hpp"
#include "sift/calibration/fit_file.hpp"
#include "sift/core/errors.hpp"
#include "sift/process_models/registry.hpp"

namespace {

using nlohmann::json;
using sift::core::InputError;
namespace cal = sift::calibration;

// The InputError that `f` throws (a failure if it throws none).
InputError error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e;
  }
  ADD_FAILURE() << "no InputError";
  return {"", "", ""};
}

// A fit of the three-parameter model as sift fit writes it (the covariance from one of its fits, whose
// off-diagonal pairs differ in the last digits).
json good_fit() {
  return json::parse(R"({
    "model": "shape-constant",
    "parameters": {"attempts_per_m": {"value": 150.0}, "exponent": {"value": 1.0},
                   "shape_sensitivity": {"value": 0.0}},
    "confidence": 0.95, "dof": 9,
    "covariance": {"names": ["exponent", "shape_sensitivity", "attempts_per_m"],
                   "log_scale": [false, false, true],
                   "working": [[2.5943261474445467e-32, 7.208382627757245e-33, 4.40533659518864e-32],
                               [7.208382627757249e-33, 3.431915354667693e-32, -9.249965450642356e-33],
                               [4.4053365951886394e-32, -9.249965450642354e-33, 9.988120656764786e-32]]}
  })");
}

InputError fit_error(const std::string& text) {
  return error_of([&] {
    const auto f = cal::parse_fit_json(text, "fit.json");
    cal::parameter_vector(sift::process_models::find_model(f.model), f, "fit.json");
  });
}

}  // namespace

TEST(FitJsonInput, TheGoodFitIsAccepted) {
  const auto f = cal::parse_fit_json(good_fit().dump(), "fit.json");
  EXPECT_EQ(f.dof, 9);
  EXPECT_EQ(f.working_covariance.size(), 9u);
  EXPECT_EQ(cal::parameter_vector(sift::process_models::find_model(f.model), f, "fit.json").size(), 3u);
}

TEST(FitJsonInput, ANumberBeyondDoubleIsAnInputError) {
  // nlohmann::json throws out_of_range, not parse_error, for 1e400: it used to escape the parser.
  const InputError e = fit_error(R"({"model": "geometric-constant", "parameters":
                                       {"attempts_per_m": {"value": 1e400}}})");
  EXPECT_EQ(e.field(), "fit.json");
  EXPECT_NE(std::string(e.what()).find("1e400"), std::string::npos) << e.what();
}

TEST(FitJsonInput, DofAndConfidenceOfTheWrongTypeOrRange) {
  for (const auto& [key, value] : std::vector<std::pair<std::string, json>>{{"dof", "9"},
                                                                            {"dof", 9.5},
                                                                            {"dof", -1},
                                                                            {"dof", 3000000000LL},
                                                                            {"confidence", "0.95"},
                                                                            {"confidence", 1.0},
                                                                            {"confidence", 0.0},
                                                                            {"confidence", nullptr}}) {
    json j = good_fit();
    j[key] = value;
    const InputError e = fit_error(j.dump());
    EXPECT_EQ(e.field(), "fit.json: " + key) << e.what();
    EXPECT_EQ(e.value(), value.dump());
  }
}

TEST(FitJsonInput, ACovarianceMustBeOne) {
  {
    json j = good_fit();
    j["covariance"]["working"][0][1] = 1e-31;  // working[1][0] is 7.2e-33
    const InputError e = fit_error(j.dump());
    EXPECT_EQ(e.field(), "fit.json: covariance.working[0][1]");
    EXPECT_NE(e.allowed().find("symmetric"), std::string::npos) << e.what();
  }
  {
    json j = good_fit();
    j["covariance"]["working"][2][2] = -1e-32;
    const InputError e = fit_error(j.dump());
    EXPECT_EQ(e.field(), "fit.json: covariance.working[2][2]");
    EXPECT_NE(e.allowed().find(">= 0"), std::string::npos) << e.what();
  }
  {
    json j = good_fit();
    j["covariance"]["names"][1] = "exponent";
    EXPECT_EQ(fit_error(j.dump()).field(), "fit.json: covariance.names");
  }
  {
    json j = good_fit();
    j["covariance"]["working"][1][1] = "0.1";
    EXPECT_EQ(fit_error(j.dump()).field(), "fit.json: covariance.working");
  }
  {
    json j = good_fit();
    j["covariance"] = "none";
    EXPECT_EQ(fit_error(j.dump()).field(), "fit.json: covariance");
  }
  {
    // A covariance over two of the model's three parameters would be dropped, and with it the intervals.
    json j = good_fit();
    j["covariance"] = {{"names", {"exponent", "attempts_per_m"}}, {"working", {{1e-32, 0.0}, {0.0, 1e-32}}}};
    const InputError e = fit_error(j.dump());
    EXPECT_EQ(e.field(), "fit.json: covariance.names");
    EXPECT_EQ(e.value(), "2 names");
  }
  {
    // null entries are what sift fit writes for a covariance it could not compute: accepted, no intervals.
    json j = good_fit();
    j["covariance"]["working"] = {
        {nullptr, nullptr, nullptr}, {nullptr, nullptr, nullptr}, {nullptr, nullptr, nullptr}};
    EXPECT_NO_THROW(cal::parse_fit_json(j.dump(), "fit.json"));
  }
}

namespace {

const std::string kProbeCase = sift::test::kBaseDeckToml + sift::test::kReferencePhysicsToml +
                               R"([feed]
rate_kg_s = 0.1
diameters_mm = [1.5, 2.0, 3.0]
mass_fractions = [0.3, 0.3, 0.4]
[run]
end_time_s = 2.0
)";

json good_probe() {
  return {{"case_toml", kProbeCase},
          {"static", false},
          {"vertical", false},
          {"results",
           {{{"diameter_mm", 2.0},
             {"p_dispersion", 1.25},
             {"hazard", {{{"attempt", 1}, {"at_risk", 100}, {"passes", 30}}}}}}}};
}

InputError probe_error(const std::string& text) {
  return error_of([&] { cal::from_passage_json(text, "probe.json"); });
}

}  // namespace

TEST(PassageJsonInput, TheGoodProbeIsAccepted) {
  const auto d = cal::from_passage_json(good_probe().dump(), "probe.json");
  ASSERT_EQ(d.probe.size(), 1u);
  EXPECT_EQ(d.probe[0].attempts, 100);
  EXPECT_EQ(d.probe[0].passes, 30);
}

TEST(PassageJsonInput, ANumberBeyondDoubleIsAnInputError) {
  std::string text = good_probe().dump();
  text.replace(text.find("1.25"), 4, "1e400");
  const InputError e = probe_error(text);
  EXPECT_EQ(e.field(), "probe.json");
}

TEST(PassageJsonInput, ValuesOfTheWrongTypeOrRange) {
  struct Edit {
    std::function<void(json&)> apply;
    std::string field;
  };
  const std::vector<Edit> edits = {
      {[](json& j) { j["results"][0]["hazard"][0]["at_risk"] = "100"; },
       "probe.json: results[0].hazard[0].at_risk"},
      {[](json& j) { j["results"][0]["hazard"][0]["passes"] = 101; },
       "probe.json: results[0].hazard[0].passes"},
      {[](json& j) { j["results"][0]["hazard"][0]["at_risk"] = -1; },
       "probe.json: results[0].hazard[0].at_risk"},
      {[](json& j) { j["results"][0]["hazard"][0] = 5; }, "probe.json: results[0].hazard[0]"},
      {[](json& j) { j["results"][0]["p_dispersion"] = nullptr; }, "probe.json: results[0].p_dispersion"},
      {[](json& j) { j["results"][0]["p_dispersion"] = 0.5; }, "probe.json: results[0].p_dispersion"},
      {[](json& j) { j["results"][0]["diameter_mm"] = "2"; }, "probe.json: results[0].diameter_mm"},
      {[](json& j) { j["results"][0]["diameter_mm"] = 0; }, "probe.json: results[0].diameter_mm"},
      {[](json& j) { j["results"][0] = "x"; }, "probe.json: results[0]"},
      {[](json& j) { j["static"] = "no"; }, "probe.json: static"},
  };
  for (const auto& e : edits) {
    json j = good_probe();
    e.apply(j);
    const InputError err = probe_error(j.dump());
    EXPECT_EQ(err.field(), e.field) << err.what();
    EXPECT_FALSE(err.value().empty());
  }
}
