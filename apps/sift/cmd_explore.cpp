// sift explore SPACE.toml -o DIR [--json]: active learning over a design space (sift/workflows/explore.hpp:
// each round fits the space's model, ranks the candidates by the width of their 95 % bands, and runs the DEM
// at the widest, resumably). This file parses the flags, calls the workflow and prints its document.
#include <cmath>
#include <cstdio>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>

#include "commands.hpp"
#include "sift/workflows/explore.hpp"

namespace sift::app {
namespace {

using nlohmann::json;

std::string fmt(double x, const char* spec = "%.4g") {
  if (!std::isfinite(x)) return x > 0 ? "inf" : "-";
  char buf[64];
  std::snprintf(buf, sizeof buf, spec, x);
  return buf;
}

std::string params_text(const json& fit) {
  if (fit.is_null()) return "(no fit)";
  std::string out;
  for (const auto& p : fit["parameters"]) {
    auto v = [](const json& x) { return x.is_number() ? x.get<double>() : NAN; };
    out += (out.empty() ? "" : ", ") + p["name"].get<std::string>() + " " + fmt(v(p["value"])) + " [" +
           fmt(v(p["ci_low"])) + ", " + fmt(v(p["ci_high"])) + "]";
  }
  return out;
}

void print_table(const json& doc) {
  const auto& e = doc["explore"];
  std::printf("sift explore: %s; model %s, %zu candidates, budget %d runs, target %s pp\n",
              doc["space"].get<std::string>().c_str(), e["model"].get<std::string>().c_str(),
              e["candidates"].size(), doc["budget_runs"].get<int>(),
              fmt(doc["target_width_pp"].get<double>()).c_str());
  std::printf("%5s %5s  %-24s  %-34s  %s\n", "round", "data", "widest 95% interval", "decision",
              "fit (95% intervals)");
  for (const auto& r : doc["rounds"]) {
    const std::string widest = r["widest_interval_pp"].is_number()
                                   ? fmt(r["widest_interval_pp"].get<double>(), "%.3g") + " pp at " +
                                         r["widest_candidate"].get<std::string>()
                                   : "none (no usable fit)";
    std::string decision;
    if (r.contains("stop")) {
      decision = "stop: " + r["stop"].get<std::string>();
    } else {
      const auto& c = r["chosen"];
      decision = "run " + c["name"].get<std::string>() + " (" + fmt(c["aperture_x_mm"].get<double>()) +
                 " x " + fmt(c["aperture_y_mm"].get<double>()) + " mm)";
      if (r["run"].value("status", "") != "done") decision += " [unfinished]";
    }
    std::printf("%5d %5d  %-24s  %-34s  %s\n", r["round"].get<int>(), r["data_designs"].get<int>(),
                widest.c_str(), decision.c_str(), params_text(r["fit"]).c_str());
  }
  if (doc["rounds"].empty()) return;
  const auto& last = doc["rounds"].back();
  std::printf("\ncandidates at round %d:\n", last["round"].get<int>());
  std::printf("%6s %8s %8s %8s %8s %9s %11s %9s %20s %5s\n", "name", "a_x_mm", "a_y_mm", "b_x_mm", "b_y_mm",
              "width_mm", "widest_pp", "class_mm", "% passing [95%]", "data");
  auto v = [](const json& x) { return x.is_number() ? x.get<double>() : NAN; };
  for (const auto& c : last["candidates"]) {
    const std::string band = fmt(v(c["percent_passing"]), "%.2f") + " [" +
                             fmt(v(c["percent_passing_ci_low"]), "%.2f") + ", " +
                             fmt(v(c["percent_passing_ci_high"]), "%.2f") + "]";
    std::printf(
        "%6s %8s %8s %8s %8s %9s %11s %9s %20s %5s\n", c["name"].get<std::string>().c_str(),
        fmt(v(c["aperture_x_mm"])).c_str(), fmt(v(c["aperture_y_mm"])).c_str(), fmt(v(c["bar_x_mm"])).c_str(),
        fmt(v(c["bar_y_mm"])).c_str(), fmt(v(c["width_mm"])).c_str(),
        c["widest_interval_pp"].is_number() ? fmt(v(c["widest_interval_pp"]), "%.3g").c_str() : "none",
        fmt(v(c["widest_class_mm"])).c_str(), band.c_str(), c["has_data"].get<bool>() ? "yes" : "no");
  }
  if (doc.contains("stop_reason") && doc["stop_reason"].is_string())
    std::printf("\nstopped: %s\n", doc["stop_reason"].get<std::string>().c_str());
  std::printf("final fit: %s\n", params_text(doc["final_fit"]).c_str());
}

struct ExploreFlags {
  workflows::ExploreOptions run;
  bool json = false;
};

void explore(const ExploreFlags& f) {
  workflows::ExploreOptions o = f.run;
  o.sift_executable = "/proc/self/exe";  // the runs are children of this same binary
  const json doc = workflows::run_explore(o);
  if (f.json)
    std::printf("%s\n", doc.dump(2).c_str());
  else
    print_table(doc);
}

}  // namespace

void add_explore_command(CLI::App& app) {
  auto f = std::make_shared<ExploreFlags>();
  auto* o = &f->run;
  auto* c = app.add_subcommand(
      "explore",
      "Choose and run the DEM simulations that narrow a calibrated model's intervals most (resumable)");
  c->add_option("space", o->space_path, "design space file (TOML)")->required();
  c->add_option("-o,--output", o->dir, "output folder")->required();
  c->add_flag("--json", f->json, "print one JSON document (what DIR/rounds.json holds)");
  c->add_option("--threads", o->threads,
                "engine threads of each DEM run (default: one per idle core; kept on resume)");
  c->add_option("--progress-every", o->poll_s, "seconds between progress lines during a run (default 30)");
  c->callback([f] { explore(*f); });
}

}  // namespace sift::app
