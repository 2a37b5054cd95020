// End to end: synthetic DEM run files -> `sift fit` -> `sift report` -> the page opened in headless
// Chromium. Checks that the page loads without console messages (it has no script, so any message is an
// error: a parse problem or something it tried to fetch), that every figure is there with a drawing in
// it, and that the screenshot shows more than a blank page. The Chromium parts skip when
// /usr/bin/chromium is absent (scripts/setup.sh installs it with SIFT_WITH_CHROMIUM=1).
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "synthetic_run.hpp"

namespace {

namespace fs = std::filesystem;

constexpr const char* kChromium = "/usr/bin/chromium";

struct Ran {
  int status;
  std::string out, err;
};

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// Through a stream: GCC 12 warns falsely (-Wrestrict) on the string concatenation here.
std::string q(const fs::path& p) {
  std::ostringstream s;
  s << '\'' << p.string() << '\'';
  return s.str();
}

class ReportEndToEnd : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = fs::temp_directory_path() / ("sift_report_e2e_" + std::to_string(::getpid()));
    fs::create_directories(dir_);
    unsigned seed = 21;
    for (const auto& d : sift::testing::synthetic_designs()) {
      const fs::path p = dir_ / (d.name + ".h5");
      sift::testing::write_synthetic_run(p.string(), d, 300, seed++);
      runs_.append(1, ' ').append(q(p));
    }
    fit_status_ = run("fit" + runs_ + " --model exponent-constant -o " + q(dir_ / "fit.json")).status;
  }
  static void TearDownTestSuite() { fs::remove_all(dir_); }

  static Ran run(const std::string& args, const std::string& env = "") {
    static int calls = 0;  // test-local counter for unique capture files
    const fs::path out = dir_ / ("out" + std::to_string(++calls)),
                   err = dir_ / ("err" + std::to_string(calls));
    const std::string cmd = env + " \"" + SIFT_BINARY + "\" " + args + " > " + q(out) + " 2> " + q(err);
    const int raw = std::system(cmd.c_str());
    return {WIFEXITED(raw) ? WEXITSTATUS(raw) : -1, slurp(out), slurp(err)};
  }

  static fs::path dir_;
  static std::string runs_;
  static int fit_status_;
};
fs::path ReportEndToEnd::dir_;
std::string ReportEndToEnd::runs_;
int ReportEndToEnd::fit_status_ = -1;

TEST_F(ReportEndToEnd, BadInputsAndMissingGnuplot) {
  const fs::path missing = dir_ / "missing.h5";
  auto r = run("report" + runs_ + " " + q(missing) + " -o " + q(dir_ / "x.html"));
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_NE(r.err.find(missing.string()), std::string::npos) << r.err;
  const fs::path bad_fit = dir_ / "bad-fit.json";
  std::ofstream(bad_fit) << "{\"model\": 3}";
  r = run("report" + runs_ + " --fit " + q(bad_fit) + " -o " + q(dir_ / "x.html"));
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_NE(r.err.find(bad_fit.string()), std::string::npos) << r.err;
  r = run("report" + runs_ + " -o " + q(dir_ / "x.html"), "SIFT_GNUPLOT=/nonexistent/gnuplot");
  EXPECT_EQ(r.status, 1) << r.err;
  EXPECT_NE(r.err.find("gnuplot not found"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir_ / "x.html"));
}

TEST_F(ReportEndToEnd, PageRendersInChromium) {
  ASSERT_EQ(fit_status_, 0) << "sift fit on the synthetic runs failed";
  const auto fit = nlohmann::json::parse(slurp(dir_ / "fit.json"));
  ASSERT_EQ(fit["leave_one_out"].size(), 3u);

  const fs::path html = dir_ / "report.html", csv = dir_ / "csv";
  const auto r =
      run("report" + runs_ + " --fit " + q(dir_ / "fit.json") + " -o " + q(html) + " --pdf --csv " + q(csv));
  ASSERT_EQ(r.status, 0) << r.err;
  // Three designs: passing, along-deck, p per attempt and attempt histogram each, partition and parity.
  constexpr int kFigures = 14;
  for (int n = 1; n <= kFigures; ++n) {
    const fs::path pdf = dir_ / ("report_fig" + std::to_string(n) + ".pdf");
    ASSERT_TRUE(fs::exists(pdf)) << pdf;
    EXPECT_GT(fs::file_size(pdf), 1000u) << pdf;
  }
  EXPECT_FALSE(fs::exists(dir_ / ("report_fig" + std::to_string(kFigures + 1) + ".pdf")));
  int csvs = 0;
  for (const auto& e : fs::directory_iterator(csv)) csvs += e.path().extension() == ".csv";
  EXPECT_EQ(csvs, kFigures);

  if (!fs::exists(kChromium)) GTEST_SKIP() << kChromium << " is absent: the browser checks are skipped";
  const fs::path profile = dir_ / "profile", dom = dir_ / "dom.html", log = dir_ / "chromium.log";
  const std::string flags = std::string(kChromium) +
                            " --headless --no-sandbox --disable-gpu --disable-quic --no-first-run "
                            "--disable-background-networking --disable-component-update --disable-sync "
                            "--user-data-dir=" +
                            q(profile);
  const std::string url = "'file://" + html.string() + "'";
  int raw = std::system(("timeout 90 " + flags + " --enable-logging=stderr --v=0 --dump-dom " + url + " > " +
                         q(dom) + " 2> " + q(log))
                            .c_str());
  ASSERT_TRUE(WIFEXITED(raw) && WEXITSTATUS(raw) == 0) << slurp(log);
  const std::string page = slurp(dom), messages = slurp(log);

  // Loaded: the whole document came through the parser.
  EXPECT_NE(page.find("<h1>sift screening report</h1>"), std::string::npos);
  EXPECT_NE(page.find("</footer>"), std::string::npos);
  // No console output of any kind (Chromium logs page console messages as ":CONSOLE").
  std::istringstream lines(messages);
  for (std::string line; std::getline(lines, line);) {
    EXPECT_EQ(line.find(":CONSOLE"), std::string::npos) << line;
    EXPECT_EQ(line.find("Uncaught"), std::string::npos) << line;
  }
  // Every figure, each with a drawing: an <svg> holding curves or markers and text.
  for (int n = 1; n <= kFigures; ++n) {
    const std::string open = "<figure id=\"fig-" + std::to_string(n) + "\"";
    const auto at = page.find(open);
    ASSERT_NE(at, std::string::npos) << "figure " << n << " missing";
    const auto end = page.find("</figure>", at);
    ASSERT_NE(end, std::string::npos);
    const std::string fig = page.substr(at, end - at);
    const auto svg = fig.find("<svg"), svg_end = fig.find("</svg>");
    ASSERT_NE(svg, std::string::npos) << "figure " << n << " has no <svg>";
    ASSERT_NE(svg_end, std::string::npos);
    const std::string drawing = fig.substr(svg, svg_end - svg);
    EXPECT_GT(drawing.size(), 2000u) << "figure " << n;
    EXPECT_NE(drawing.find("<path"), std::string::npos) << "figure " << n;
    EXPECT_NE(drawing.find("<text"), std::string::npos) << "figure " << n;
    EXPECT_EQ(fig.find("no data to plot"), std::string::npos) << "figure " << n << " is empty";
  }
  EXPECT_EQ(page.find("<figure id=\"fig-" + std::to_string(kFigures + 1) + "\""), std::string::npos);
  EXPECT_NE(page.find("id=\"loo-table\""), std::string::npos);
  EXPECT_NE(page.find("exponent-constant"), std::string::npos);

  const fs::path png = dir_ / "out.png";
  raw = std::system(("cd " + q(dir_) + " && timeout 90 " + flags + " --screenshot=" + q(png) +
                     " --window-size=1200,3000 " + url + " > /dev/null 2> " + q(log))
                        .c_str());
  ASSERT_TRUE(WIFEXITED(raw) && WEXITSTATUS(raw) == 0) << slurp(log);
  ASSERT_TRUE(fs::exists(png)) << slurp(log);
  const std::string image = slurp(png);
  EXPECT_EQ(image.substr(0, 8), std::string("\x89PNG\r\n\x1a\n", 8));
  // A blank 1200 x 3000 page compresses to a few kB; tables, text and plots take far more.
  EXPECT_GT(image.size(), 100000u);
}

}  // namespace
