#pragma once
// Rendering figure specifications with gnuplot, run as a child process: the svg terminal for the report
// (inlined into the HTML) and pdfcairo for `--pdf`. The data travel inside the script as datablocks, so
// one temporary script file per figure is all gnuplot reads.
#include <filesystem>
#include <string>

#include "sift/report/figures.hpp"

namespace sift::report {

/// The gnuplot script that draws `f` as SVG into `svg_path` and, when `pdf_path` is not empty, as PDF
/// into `pdf_path`. Pure: exposed for tests.
std::string gnuplot_script(const Figure& f, const std::string& svg_path, const std::string& pdf_path = "");

/// Text as a gnuplot single-quoted string literal (quotes doubled, control characters replaced).
std::string gnuplot_quote(const std::string& text);

class GnuplotRenderer {
 public:
  /// `executable` is looked up on PATH unless it contains a '/'. Throws core::RuntimeFailure with a
  /// message saying how to install gnuplot when it cannot be found, or when no temporary folder can be
  /// made.
  explicit GnuplotRenderer(std::string executable = "gnuplot");
  ~GnuplotRenderer();
  GnuplotRenderer(const GnuplotRenderer&) = delete;
  GnuplotRenderer& operator=(const GnuplotRenderer&) = delete;

  /// Draw `f`; returns the SVG document gnuplot wrote, and writes the PDF when `pdf_path` is given.
  /// A gnuplot failure is a core::RuntimeFailure quoting gnuplot's messages.
  std::string render(const Figure& f, const std::string& pdf_path = "");

  const std::string& executable() const { return executable_; }

 private:
  std::string executable_;      // resolved path
  std::filesystem::path work_;  // private temporary folder, removed by the destructor
  int count_ = 0;               // figures drawn, to name the temporary files
};

}  // namespace sift::report
