// Process-model micro-benchmarks: one prediction per model (the `sift predict` budget is < 1 ms per
// design), a 10,000-design sweep, and a 4-parameter joint fit to 7 designs x 8 classes (budget < 1 s).
#include <benchmark/benchmark.h>

#include <random>
#include <vector>

#include "sift/calibration/fit.hpp"
#include "sift/core/feed.hpp"
#include "sift/core/screen_design.hpp"
#include "sift/process_models/partition.hpp"
#include "sift/process_models/registry.hpp"

namespace {

namespace pm = sift::process_models;
namespace cal = sift::calibration;
using sift::core::Feed;
using sift::core::ScreenDesign;

Feed feed8() {
  Feed f;
  double sum = 0;
  for (double d : {1.0, 1.5, 2.0, 2.5, 3.0, 3.25, 3.5, 4.0}) {
    f.classes.push_back({d * 1e-3, d * d * d});
    sum += d * d * d;
  }
  for (auto& c : f.classes) c.mass_fraction /= sum;
  return f;
}

void BM_Predict(benchmark::State& state, std::string name) {
  const auto m = pm::find_model(name);
  const auto theta = m.defaults();
  const auto feed = feed8();
  ScreenDesign s;
  s.aperture_y = 7e-3;
  for (auto _ : state) {
    auto r = m.predict(s, feed, theta, 10);
    benchmark::DoNotOptimize(r.classes.data());
  }
}

void BM_SweepWithPartition(benchmark::State& state) {
  // What `sift predict --vary` does per design: predict and summarise the partition curve.
  const auto m = pm::find_model("shape-depth");
  const auto theta = m.defaults();
  const auto feed = feed8();
  const auto d = feed.diameters();
  const int n = static_cast<int>(state.range(0));
  for (auto _ : state) {
    ScreenDesign s;
    for (int k = 0; k < n; ++k) {
      s.aperture_y = 3.5e-3 + 6.5e-3 * k / n;
      const auto r = m.predict(s, feed, theta, 10);
      const auto e = r.partition_to_oversize();
      benchmark::DoNotOptimize(pm::summarize_partition(d, e));
    }
  }
  state.SetItemsProcessed(state.iterations() * n);
}

std::vector<cal::DesignData> shape_series_data(const pm::ModelEntry& m, const std::vector<double>& truth) {
  std::mt19937_64 rng(1);
  std::vector<cal::DesignData> out;
  const ScreenDesign base;
  std::vector<ScreenDesign> designs = {base};
  for (double f : {1.5, 2.0, 3.0}) {
    ScreenDesign along = base, across = base;
    along.aperture_y *= f;
    along.bar_y =
        sift::core::bar_for_open_area(along.aperture_y, base.pitch_x(), base.aperture_x, base.open_area());
    across.aperture_x *= f;
    across.bar_x =
        sift::core::bar_for_open_area(across.aperture_x, base.pitch_y(), base.aperture_y, base.open_area());
    designs.push_back(along);
    designs.push_back(across);
  }
  for (std::size_t j = 0; j < designs.size(); ++j) {
    cal::DesignData dd;
    dd.name = std::to_string(j);
    dd.design = designs[j];
    dd.feed = feed8();
    dd.segments = 10;
    const auto truth_r = m.predict(dd.design, dd.feed, truth, 10);
    for (const auto& c : truth_r.classes) {
      std::binomial_distribution<long long> b(2000, c.fraction_passing);
      sift::core::ClassPassing o;
      o.diameter = c.diameter;
      o.fed_count = 2000;
      o.passed_count = static_cast<double>(b(rng));
      o.fraction_passing = o.passed_count / 2000;
      dd.observed.classes.push_back(o);
    }
    out.push_back(dd);
  }
  return out;
}

void BM_Fit4Params7Designs(benchmark::State& state) {
  const auto m = pm::find_model("shape-depth");
  const auto data = shape_series_data(m, {1.4, 0.6, 140.0, 2.0});
  cal::FitOptions o;
  o.leave_one_out = state.range(0) != 0;
  for (auto _ : state) {
    auto fit = cal::fit_model(m, data, o);
    benchmark::DoNotOptimize(fit.chi2);
  }
}

}  // namespace

BENCHMARK_CAPTURE(BM_Predict, geometric_constant, std::string("geometric-constant"));
BENCHMARK_CAPTURE(BM_Predict, shape_constant, std::string("shape-constant"));
BENCHMARK_CAPTURE(BM_Predict, shape_depth, std::string("shape-depth"));
BENCHMARK_CAPTURE(BM_Predict, ferrara_preti, std::string("ferrara-preti"));
BENCHMARK_CAPTURE(BM_Predict, subasinghe_kelly, std::string("subasinghe-kelly"));
BENCHMARK_CAPTURE(BM_Predict, shape_conveyed, std::string("shape-conveyed"));
BENCHMARK(BM_SweepWithPartition)->Arg(10000)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Fit4Params7Designs)->Arg(0)->Arg(1)->ArgName("leave_one_out")->Unit(benchmark::kMillisecond);
