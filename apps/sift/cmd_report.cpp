// sift report RUN.h5... [--fit FIT.json...] -o REPORT.html [--pdf] [--csv DIR]: one self-contained HTML
// page with the DEM passings, attempt statistics, partition curves and the fitted models against them.
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <string>
#include <vector>

#include "commands.hpp"
#include "sift/report/report.hpp"

namespace sift::app {
namespace {

void run_report(const report::ReportOptions& options) {
  report::ReportOptions o = options;
  // Where gnuplot is not on PATH (or another build is wanted) it can be named explicitly.
  if (const char* g = std::getenv("SIFT_GNUPLOT"); g && *g) o.gnuplot = g;
  const auto files = report::write_report(o);
  std::fprintf(stderr, "sift report: %d figures from %zu run file%s and %zu fit file%s\n", files.figures,
               o.runs.size(), o.runs.size() == 1 ? "" : "s", o.fits.size(), o.fits.size() == 1 ? "" : "s");
  std::printf("wrote %s\n", files.html.c_str());
  for (const auto& p : files.pdfs) std::printf("wrote %s\n", p.c_str());
  for (const auto& p : files.csvs) std::printf("wrote %s\n", p.c_str());
}

}  // namespace

void add_report_command(CLI::App& app) {
  auto o = std::make_shared<report::ReportOptions>();
  auto* c =
      app.add_subcommand("report", "Make an HTML report of DEM runs and fitted models (figures by gnuplot)");
  c->add_option("runs", o->runs, "run files (RUN.h5), one design each")->required();
  // One file per --fit, repeated, so that the option never swallows the run files after it.
  c->add_option("--fit", o->fits, "fit file (FIT.json) whose model is drawn against the runs; repeatable")
      ->allow_extra_args(false);
  c->add_option("-o,--output", o->output, "the report to write (REPORT.html)")->required();
  c->add_flag("--pdf", o->pdf, "also write every figure as PDF next to the report (REPORT_figN.pdf)");
  c->add_option("--csv", o->csv_dir, "also write the plotted data as CSV files into this folder");
  c->callback([o] { run_report(*o); });
}

}  // namespace sift::app
