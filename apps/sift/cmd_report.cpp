// sift report RUN.h5|SUMMARY.json... [--fit FIT.json...] -o REPORT.html [--pdf] [--csv DIR]: one
// self-contained HTML page with the DEM passings, attempt statistics, partition curves and the fitted
// models against them. A run summary (the JSON `sift study` keeps in summaries/) stands for its run, so a
// study's report can be remade from what the study commits, without the run files.
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "commands.hpp"
#include "json_out.hpp"
#include "sift/core/errors.hpp"
#include "sift/report/report.hpp"

namespace sift::app {
namespace {

void run_report(const report::ReportOptions& options) {
  report::ReportOptions o = options;
  o.runs.clear();
  for (const auto& p : options.runs) {
    const auto ext = std::filesystem::path(p).extension().string();
    if (ext != ".json" && ext != ".JSON") {
      o.runs.push_back(p);
      continue;
    }
    std::ifstream in(p, std::ios::binary);
    if (!in) throw core::InputError("run file", p, "a readable run file (RUN.h5) or run summary (.json)");
    std::ostringstream ss;
    ss << in.rdbuf();
    nlohmann::json j;
    try {
      j = nlohmann::json::parse(ss.str());
    } catch (const nlohmann::json::exception& e) {
      throw core::InputError("run file", p, std::string("a run summary in JSON (") + e.what() + ")");
    }
    o.run_data.emplace_back(p, run_from_json(j, p));
  }
  // Where gnuplot is not on PATH (or another build is wanted) it can be named explicitly.
  if (const char* g = std::getenv("SIFT_GNUPLOT"); g && *g) o.gnuplot = g;
  const auto files = report::write_report(o);
  const std::size_t runs = options.runs.size();
  std::fprintf(stderr, "sift report: %d figures from %zu run file%s and %zu fit file%s\n", files.figures,
               runs, runs == 1 ? "" : "s", o.fits.size(), o.fits.size() == 1 ? "" : "s");
  std::printf("wrote %s\n", files.html.c_str());
  for (const auto& p : files.pdfs) std::printf("wrote %s\n", p.c_str());
  for (const auto& p : files.csvs) std::printf("wrote %s\n", p.c_str());
}

}  // namespace

void add_report_command(CLI::App& app) {
  auto o = std::make_shared<report::ReportOptions>();
  auto* c =
      app.add_subcommand("report", "Make an HTML report of DEM runs and fitted models (figures by gnuplot)");
  c->add_option("runs", o->runs,
                "run files (RUN.h5) or run summaries (.json, as sift study keeps them), one design each")
      ->required();
  // One file per --fit, repeated, so that the option never swallows the run files after it.
  c->add_option("--fit", o->fits, "fit file (FIT.json) whose model is drawn against the runs; repeatable")
      ->allow_extra_args(false);
  c->add_option("-o,--output", o->output, "the report to write (REPORT.html)")->required();
  c->add_flag("--pdf", o->pdf, "also write every figure as PDF next to the report (REPORT_figN.pdf)");
  c->add_option("--csv", o->csv_dir, "also write the plotted data as CSV files into this folder");
  c->callback([o] { run_report(*o); });
}

}  // namespace sift::app
