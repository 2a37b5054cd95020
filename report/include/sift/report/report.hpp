#pragma once
// `sift report`: run files and fit files in, one self-contained HTML page out (plus PDFs of the figures
// and CSVs of the plotted data on request). The steps are the library's parts in turn:
// load_report_data (data.hpp) -> build_figures (figures.hpp) -> GnuplotRenderer (gnuplot.hpp) ->
// assemble_html (html.hpp).
#include <string>
#include <utility>
#include <vector>

#include "sift/io/run_file.hpp"

namespace sift::report {

struct ReportOptions {
  std::vector<std::string> runs;  // RUN.h5 files, one design each
  /// Runs already read (source name, data), reported after `runs`: what a study has from summaries.
  std::vector<std::pair<std::string, core::RunData>> run_data;
  std::vector<std::string> fits;  // fit.json files
  std::string output;             // REPORT.html
  bool pdf = false;               // also REPORT_figN.pdf next to the report
  std::string csv_dir;            // when not empty: the plotted data as CSV files there
  std::string gnuplot = "gnuplot";
};

struct ReportFiles {
  std::string html;
  std::vector<std::string> pdfs;
  std::vector<std::string> csvs;
  int figures = 0;
};

/// Make the report. Bad inputs (unreadable run or fit file, unwritable output) are core::InputErrors
/// naming the file; a missing or failing gnuplot is a core::RuntimeFailure.
ReportFiles write_report(const ReportOptions& options);

}  // namespace sift::report
