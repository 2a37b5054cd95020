#include "sift/report/gnuplot.hpp"

#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>
#include <vector>

#include "sift/core/errors.hpp"

extern char** environ;

namespace sift::report {
namespace {

namespace fs = std::filesystem;

// Okabe-Ito colours (distinguishable with the common colour-vision deficiencies), then grey. Every style
// index also has its own point type and dash pattern, so series stay apart in grey print.
constexpr std::array<const char*, 8> kColors = {"#0072b2", "#d55e00", "#009e73", "#cc79a7",
                                                "#e69f00", "#56b4e9", "#000000", "#7f7f7f"};
// Filled circle, square, triangle, diamond, then open forms, inverted triangle, cross, plus.
constexpr std::array<int, 10> kPoints = {7, 5, 9, 13, 6, 4, 8, 12, 11, 2};
constexpr std::array<const char*, 8> kDashes = {
    "1", "(10,6)", "(3,4)", "(12,4,3,4)", "(12,4,3,4,3,4)", "(24,8)", "(6,10)", "(16,4,6,4)"};

template <class A>
auto cycle(const A& table, int index) {
  const int n = static_cast<int>(table.size());
  return table[static_cast<std::size_t>(((index % n) + n) % n)];
}

std::string number(double x) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.10g", x);
  return buf;
}

bool is_error_kind(SeriesKind k) {
  return k == SeriesKind::kErrorBars || k == SeriesKind::kErrorLines;
}

std::string with_clause(const Series& s) {
  std::string style;
  switch (s.kind) {
    case SeriesKind::kPoints:
      style = "points";
      break;
    case SeriesKind::kErrorBars:
      style = "yerrorbars";
      break;
    case SeriesKind::kErrorLines:
      style = "yerrorlines";
      break;
    case SeriesKind::kLines:
      style = "lines";
      break;
    case SeriesKind::kLinesPoints:
      style = "linespoints";
      break;
  }
  std::string w = "with " + style + " lc rgb '" + cycle(kColors, s.color) + "' lw 1.5";
  if (s.kind != SeriesKind::kPoints && s.kind != SeriesKind::kErrorBars)
    w += " dt " + std::string(cycle(kDashes, s.dash));
  if (s.kind != SeriesKind::kLines) w += " pt " + std::to_string(cycle(kPoints, s.point)) + " ps 1.1";
  return w;
}

std::string terminal_setup(const Figure& f) {
  std::ostringstream o;
  o << "set title " << gnuplot_quote(f.title) << "\n"
    << "set xlabel " << gnuplot_quote(f.x_label) << "\n"
    << "set ylabel " << gnuplot_quote(f.y_label) << "\n"
    << "set grid lc rgb '#d9d9d9' lw 0.8\n"
    // Opaque: gnuplot then draws the key after the data, in groups of its own, so that a layout check
    // tells the key's samples from the data (tests/e2e/test_report_browser.cpp).
    << "set key " << f.key << " Left reverse box lc rgb '#bfbfbf' opaque samplen 3 spacing 1.1\n"
    << "set tics out nomirror\n"
    << "set border 3\n";
  return o.str();
}

/// Searches PATH for `name` (or checks it directly when it has a '/'); empty when not found.
std::string find_executable(const std::string& name) {
  auto usable = [](const fs::path& p) { return ::access(p.c_str(), X_OK) == 0 && !fs::is_directory(p); };
  if (name.find('/') != std::string::npos) return usable(name) ? name : "";
  const char* path = std::getenv("PATH");
  std::string dirs = path ? path : "/usr/local/bin:/usr/bin:/bin";
  std::size_t start = 0;
  while (start <= dirs.size()) {
    const auto end = std::min(dirs.find(':', start), dirs.size());
    const std::string dir = dirs.substr(start, end - start);
    const fs::path candidate = fs::path(dir.empty() ? "." : dir) / name;
    if (usable(candidate)) return candidate.string();
    start = end + 1;
  }
  return "";
}

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

}  // namespace

std::string gnuplot_quote(const std::string& text) {
  std::string q = "'";
  for (char c : text) {
    if (c == '\'') {
      q += "''";
    } else if (static_cast<unsigned char>(c) < 0x20 || c == 0x7f) {
      q += ' ';
    } else {
      q += c;
    }
  }
  return q + "'";
}

std::string gnuplot_script(const Figure& f, const std::string& svg_path, const std::string& pdf_path) {
  std::ostringstream o;
  o << "set encoding utf8\n"
    << "set terminal svg size 900,520 dynamic noenhanced font 'Sans,12' background '#ffffff'\n"
    << "set output " << gnuplot_quote(svg_path) << "\n"
    << terminal_setup(f);

  std::vector<std::size_t> drawn;  // series with at least one finite point
  for (std::size_t k = 0; k < f.series.size(); ++k) {
    const auto& s = f.series[k];
    std::ostringstream rows;
    bool any = false;
    for (std::size_t i = 0; i < s.x.size() && i < s.y.size(); ++i) {
      if (!std::isfinite(s.x[i]) || !std::isfinite(s.y[i])) continue;
      any = true;
      rows << number(s.x[i]) << " " << number(s.y[i]);
      if (is_error_kind(s.kind)) {
        // A point without an interval still gets drawn, with a bar of zero length.
        const double lo = i < s.y_low.size() && std::isfinite(s.y_low[i]) ? s.y_low[i] : s.y[i];
        const double hi = i < s.y_high.size() && std::isfinite(s.y_high[i]) ? s.y_high[i] : s.y[i];
        rows << " " << number(lo) << " " << number(hi);
      }
      rows << "\n";
    }
    if (!any) continue;
    o << "$s" << k << " << EOD\n" << rows.str() << "EOD\n";
    drawn.push_back(k);
  }

  if (drawn.empty()) {
    // Nothing measured (e.g. no class passed): an empty frame that says so, rather than no figure.
    o << "set xrange [0:1]\nset yrange [0:1]\nunset key\nunset xtics\nunset ytics\n"
      << "set label 1 'no data to plot' at graph 0.5, 0.5 center font 'Sans,14'\n"
      << "plot 2 notitle\n";
  } else {
    if (f.log_x) o << "set logscale x\n";
    if (f.log_y) o << "set logscale y\n";
    if (f.x_range)
      o << "set xrange [" << number(f.x_range->first) << ":" << number(f.x_range->second) << "]\n";
    if (f.y_range)
      o << "set yrange [" << number(f.y_range->first) << ":" << number(f.y_range->second) << "]\n";
    if (!f.x_tics.empty()) {
      o << "set xtics (";
      for (std::size_t k = 0; k < f.x_tics.size(); ++k) o << (k ? ", " : "") << number(f.x_tics[k]);
      o << ")\n";
    }
    o << "plot ";
    for (std::size_t j = 0; j < drawn.size(); ++j) {
      const auto& s = f.series[drawn[j]];
      o << (j ? ", \\\n     " : "") << "$s" << drawn[j] << " using "
        << (is_error_kind(s.kind) ? "1:2:3:4" : "1:2") << " " << with_clause(s)
        << (s.title.empty() ? std::string(" notitle") : " title " + gnuplot_quote(s.title));
    }
    o << "\n";
  }
  if (!pdf_path.empty()) {
    o << "set terminal pdfcairo size 16cm,10cm noenhanced font 'Sans,9'\n"
      << "set output " << gnuplot_quote(pdf_path) << "\n"
      << "replot\n";
  }
  o << "set output\n";
  return o.str();
}

GnuplotRenderer::GnuplotRenderer(std::string executable) {
  executable_ = find_executable(executable);
  if (executable_.empty())
    throw core::RuntimeFailure("gnuplot not found (looked for '" + executable +
                               "' on PATH): sift report draws its figures with gnuplot; install it "
                               "(Debian/Ubuntu: apt-get install gnuplot-nox)");
  std::string tmpl = (fs::temp_directory_path() / "sift-report-XXXXXX").string();
  std::vector<char> buf(tmpl.begin(), tmpl.end());
  buf.push_back('\0');
  if (!::mkdtemp(buf.data()))
    throw core::RuntimeFailure("cannot make a temporary folder for gnuplot in " +
                               fs::temp_directory_path().string() + ": " + std::strerror(errno));
  work_ = buf.data();
}

GnuplotRenderer::~GnuplotRenderer() {
  std::error_code ec;
  fs::remove_all(work_, ec);
}

std::string GnuplotRenderer::render(const Figure& f, const std::string& pdf_path) {
  const std::string stem = "fig" + std::to_string(++count_);
  const fs::path script = work_ / (stem + ".gp"), svg = work_ / (stem + ".svg"),
                 log = work_ / (stem + ".log");
  {
    std::ofstream out(script, std::ios::binary | std::ios::trunc);
    out << gnuplot_script(f, svg.string(), pdf_path);
    if (!out) throw core::RuntimeFailure("cannot write the gnuplot script " + script.string());
  }
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, STDIN_FILENO, "/dev/null", O_RDONLY, 0);
  posix_spawn_file_actions_addopen(&actions, STDOUT_FILENO, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_adddup2(&actions, STDOUT_FILENO, STDERR_FILENO);
  std::string arg0 = executable_, arg1 = script.string();
  char* argv[] = {arg0.data(), arg1.data(), nullptr};
  pid_t pid = 0;
  const int rc = ::posix_spawn(&pid, executable_.c_str(), &actions, nullptr, argv, environ);
  posix_spawn_file_actions_destroy(&actions);
  if (rc != 0) throw core::RuntimeFailure("cannot run gnuplot (" + executable_ + "): " + std::strerror(rc));
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0) {
    if (errno != EINTR)
      throw core::RuntimeFailure("waiting for gnuplot failed: " + std::string(std::strerror(errno)));
  }
  const std::string messages = slurp(log);
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0)
    throw core::RuntimeFailure("gnuplot (" + executable_ + ") failed on figure '" + f.id + "': " + messages);
  std::string out = slurp(svg);
  if (out.find("<svg") == std::string::npos)
    throw core::RuntimeFailure("gnuplot wrote no SVG for figure '" + f.id + "': " + messages);
  if (!pdf_path.empty() && !fs::exists(pdf_path))
    throw core::RuntimeFailure("gnuplot wrote no PDF " + pdf_path + ": " + messages);
  std::error_code ec;
  fs::remove(script, ec);
  fs::remove(svg, ec);
  fs::remove(log, ec);
  return out;
}

}  // namespace sift::report
