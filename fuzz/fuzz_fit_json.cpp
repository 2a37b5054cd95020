// Harness (c): a fit file (FIT.json, written by `sift fit`, read by `sift predict FIT.json` and by goal
// files) through calibration::load_calibrated_model: parse_fit_json, the model by name, the parameter
// vector and the covariance in the model's order, exactly as `sift predict` and `sift optimize` read it.
// An accepted fit must have every parameter finite and in its bounds, and a covariance that is used only
// if it is one: each of the model's parameters once, a variance >= 0 on the diagonal, a finite t
// multiplier (a confidence level in (0, 1) and dof > 0).
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <fstream>
#include <set>
#include <string>

#include "fuzz_common.hpp"
#include "fuzz_files.hpp"
#include "sift/calibration/fit_file.hpp"
#include "sift/calibration/optimize.hpp"

namespace {

using sift::fuzz::require;

std::string fit_path() {
  static const std::string path = sift::fuzz::files_dir() + "/input.json";
  return path;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  sift::calibration::FittedModel fitted;
  const bool parsed =
      sift::fuzz::accepted([&] { fitted = sift::calibration::parse_fit_json(text, "fuzz.json"); });
  if (parsed) {
    require(fitted.dof >= 0, "dof < 0");
    require(
        fitted.working_covariance.size() == fitted.covariance_names.size() * fitted.covariance_names.size(),
        "covariance not k x k over its names");
  }

  {
    std::ofstream out(fit_path(), std::ios::binary | std::ios::trunc);
    out.write(text.data(), static_cast<std::streamsize>(text.size()));
  }
  sift::calibration::CalibratedModel m;
  const bool loaded = sift::fuzz::accepted([&] { m = sift::calibration::load_calibrated_model(fit_path()); });
  if (!loaded) return 0;
  require(parsed, "load_calibrated_model accepts what parse_fit_json refuses");
  const std::size_t k = m.model.parameters.size();
  require(m.theta.size() == k, "parameter vector of another size than the model's");
  for (std::size_t j = 0; j < k; ++j) {
    const auto& d = m.model.parameters[j];
    require(std::isfinite(m.theta[j]) && m.theta[j] >= d.lower && m.theta[j] <= d.upper,
            "parameter " + d.name + " not finite in its bounds");
  }
  if (m.cov.working.empty()) return 0;
  // A covariance that will give intervals.
  require(m.cov.working.size() == k * k, "covariance not k x k");
  require(std::isfinite(m.cov.t) && m.cov.t > 0, "a covariance whose t multiplier is not finite > 0");
  std::set<std::string> names(fitted.covariance_names.begin(), fitted.covariance_names.end());
  require(names.size() == k, "covariance names are not the model's parameters, each once");
  for (std::size_t j = 0; j < k; ++j) {
    const double v = m.cov.working[j * k + j];
    require(!std::isfinite(v) || v >= 0, "a negative variance on the covariance's diagonal");
  }
  return 0;
}
