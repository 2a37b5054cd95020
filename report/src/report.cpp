#include "sift/report/report.hpp"

#include <filesystem>
#include <fstream>

#include "sift/core/errors.hpp"
#include "sift/core/paths.hpp"
#include "sift/report/data.hpp"
#include "sift/report/figures.hpp"
#include "sift/report/gnuplot.hpp"
#include "sift/report/html.hpp"

namespace sift::report {
namespace {

namespace fs = std::filesystem;

void write_file(const fs::path& path, const std::string& text, const std::string& field) {
  // Through a temporary and a rename: a reader never sees half a report.
  const fs::path tmp = path.string() + ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) throw core::InputError(field, path.string(), "a writable path");
    out << text;
    out.flush();
    if (!out) throw core::RuntimeFailure("could not write " + tmp.string());
  }
  std::error_code ec;
  fs::rename(tmp, path, ec);
  if (ec)
    throw core::RuntimeFailure("could not rename " + tmp.string() + " to " + path.string() + ": " +
                               ec.message());
}

fs::path make_dir(const std::string& dir, const std::string& field) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec || !fs::is_directory(dir))
    throw core::InputError(field, dir, "a folder that can be created and written");
  return dir;
}

}  // namespace

ReportFiles write_report(const ReportOptions& o) {
  if (o.output.empty()) throw core::InputError("-o", "(missing)", "the report file to write (REPORT.html)");
  const fs::path out_path(o.output);
  const fs::path out_dir = out_path.has_parent_path() ? out_path.parent_path() : fs::path(".");
  if (!fs::is_directory(out_dir)) throw core::InputError("-o", o.output, "a path in an existing folder");

  ReportData data = o.runs.empty() && !o.run_data.empty() ? load_report_data({}, o.fits, true)
                                                          : load_report_data(o.runs, o.fits);
  for (const auto& [source, run] : o.run_data) data.designs.push_back(gather_design(run, source, data.fits));
  // The report names its runs and fits relative to itself: no machine path on the page.
  for (auto& f : data.fits) f.source = core::path_relative_to_file(f.source, o.output);
  for (auto& d : data.designs) d.source = core::path_relative_to_file(d.source, o.output);
  const auto figures = build_figures(data);

  ReportFiles files;
  files.figures = static_cast<int>(figures.size());
  if (!o.csv_dir.empty()) {
    const fs::path dir = make_dir(o.csv_dir, "--csv");
    for (std::size_t i = 0; i < figures.size(); ++i) {
      const fs::path p = dir / ("fig" + std::to_string(i + 1) + "-" + figures[i].id + ".csv");
      std::ofstream out(p, std::ios::binary | std::ios::trunc);
      write_csv(figures[i], out);
      if (!out) throw core::InputError("--csv", p.string(), "a writable file");
      files.csvs.push_back(p.string());
    }
  }

  GnuplotRenderer gnuplot(o.gnuplot);
  std::vector<std::string> svgs;
  for (std::size_t i = 0; i < figures.size(); ++i) {
    std::string pdf;
    if (o.pdf) {
      pdf = (out_dir / (out_path.stem().string() + "_fig" + std::to_string(i + 1) + ".pdf")).string();
      files.pdfs.push_back(pdf);
    }
    svgs.push_back(gnuplot.render(figures[i], pdf));
  }
  write_file(out_path, assemble_html(data, figures, svgs), "-o");
  files.html = out_path.string();
  return files;
}

}  // namespace sift::report
