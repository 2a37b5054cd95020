// End to end: synthetic DEM run files -> `sift fit` -> `sift report` -> the page opened in headless
// Chromium. Checks that the page loads without console messages (it has no script, so any message is an
// error: a parse problem or something it tried to fetch), that every figure is there with a drawing in
// it, and that the screenshot shows more than a blank page. The Chromium parts skip when
// /usr/bin/chromium is absent (scripts/setup.sh installs it with SIFT_WITH_CHROMIUM=1).
//
// The layout check (check_layout) renders a copy of a page with a script added, at 1280 x 900, and reads
// the drawn SVGs: every data marker and error bar inside its plot area (gnuplot's grid lines span it),
// every marker the figure promises (data-markers) drawn (gnuplot drops a point outside the axes without a
// word), no key box over a data marker or a curve point, no table or figure wider than the page or
// scrolling sideways; and no absolute path in the HTML. It runs on the demo report and on the committed
// study report. On the study report as committed before issue 24 (git show
// 2906d4b:data/studies/aperture-shape/report.html) it failed 113 times: the key over data markers in 23 of
// its 30 figures (1209 markers) and over curve or error-bar points in 22 (3698 points), no marker count to
// check against in all 30 (the p-per-attempt figures lost their points above p = 0.3 unseen), the summary
// and leave-one-out tables wider than the page (1285 and 3753 px in 1102) and scrolling sideways, and 35
// absolute paths (/tmp/st/...). The regenerated report passes.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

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

// Runs in the page once it has loaded; writes what it found as JSON into <pre id="sift-layout">.
// Coordinates are the SVG's own (gnuplot writes absolute M/L paths, translate() markers and polygon
// points), so the check does not depend on how the browser scales the drawing.
constexpr const char* kLayoutScript = R"JS(
<script>
window.addEventListener('load', function () {
  var out = {figures: 0, markers: 0, tables: 0, failures: []};
  function fail(kind, where, what) { out.failures.push({kind: kind, where: where, what: what}); }
  function nums(s) { return ((s || '').match(/-?\d+(?:\.\d+)?(?:e[-+]?\d+)?/gi) || []).map(Number); }
  function pairs(s) { var n = nums(s), p = []; for (var i = 0; i + 1 < n.length; i += 2) p.push([n[i], n[i + 1]]); return p; }
  // Collapsed sections count too: open them all before measuring.
  document.querySelectorAll('details').forEach(function (d) { d.open = true; });
  var tol = 0.6;  // px: rounding of gnuplot's two decimals
  document.querySelectorAll('figure').forEach(function (fig) {
    var name = fig.id + ' ' + (fig.getAttribute('data-figure') || '');
    var svg = fig.querySelector('svg');
    if (!svg) { fail('no-drawing', name, 'no svg'); return; }
    out.figures++;
    var x0 = Infinity, x1 = -Infinity, y0 = Infinity, y1 = -Infinity;
    svg.querySelectorAll('path.gridline').forEach(function (p) {
      pairs(p.getAttribute('d')).forEach(function (q) {
        x0 = Math.min(x0, q[0]); x1 = Math.max(x1, q[0]); y0 = Math.min(y0, q[1]); y1 = Math.max(y1, q[1]);
      });
    });
    if (!(x0 < x1 && y0 < y1)) { fail('no-plot-area', name, 'no grid lines to find the plot area by'); return; }
    function inside(q) { return q[0] >= x0 - tol && q[0] <= x1 + tol && q[1] >= y0 - tol && q[1] <= y1 + tol; }
    // An opaque gnuplot key is a white polygon drawn under its entries.
    var keys = [];
    svg.querySelectorAll('polygon').forEach(function (p) {
      if ((p.getAttribute('fill') || '').replace(/\s/g, '').toLowerCase() !== '#ffffff') return;
      var b = {x0: Infinity, x1: -Infinity, y0: Infinity, y1: -Infinity};
      pairs(p.getAttribute('points')).forEach(function (q) {
        b.x0 = Math.min(b.x0, q[0]); b.x1 = Math.max(b.x1, q[0]); b.y0 = Math.min(b.y0, q[1]); b.y1 = Math.max(b.y1, q[1]);
      });
      keys.push(b);
    });
    function under_key(q) {
      return keys.some(function (k) { return q[0] > k.x0 + tol && q[0] < k.x1 - tol && q[1] > k.y0 + tol && q[1] < k.y1 - tol; });
    }
    var markers = 0, outside = 0, covered = 0, lines_out = 0, curve_covered = 0;
    // The data: gnuplot's first drawing of each plot, <g id="..gnuplot_plot_N">; the opaque key's
    // redrawing of the entries has the id with a suffix ("-2"), added when the page was made.
    svg.querySelectorAll('g[id]').forEach(function (g) {
      if (!/gnuplot_plot_\d+$/.test(g.id)) return;
      g.querySelectorAll('use').forEach(function (u) {
        var c = (u.getAttribute('color') || '').replace(/\s/g, '').toLowerCase();
        if (c === '#ffffff') return;  // the white disc gnuplot lays under a marker
        var t = nums(u.getAttribute('transform')), q = [t[0], t[1]];
        markers++;
        if (!inside(q)) outside++;
        if (under_key(q)) covered++;
      });
      g.querySelectorAll('path').forEach(function (p) {
        pairs(p.getAttribute('d')).forEach(function (q) {
          if (!inside(q)) lines_out++;
          if (under_key(q)) curve_covered++;
        });
      });
    });
    out.markers += markers;
    if (outside) fail('marker-outside-plot', name, outside + ' markers outside the plot area');
    if (lines_out) fail('line-outside-plot', name, lines_out + ' error-bar or curve points outside the plot area');
    if (covered) fail('key-over-marker', name, covered + ' data markers under the key');
    if (curve_covered) fail('key-over-curve', name, curve_covered + ' curve or error-bar points under the key');
    var expected = fig.getAttribute('data-markers');
    if (expected === null) fail('no-marker-count', name, 'the page does not say how many markers to expect');
    else if (markers !== Number(expected))
      fail('markers-missing', name, markers + ' of ' + expected + ' markers drawn: the others lie outside the axes');
  });
  var body = document.body, cs = getComputedStyle(body), br = body.getBoundingClientRect();
  var left = br.left + parseFloat(cs.paddingLeft) - 1, right = br.right - parseFloat(cs.paddingRight) + 1;
  document.querySelectorAll('table, figure, svg').forEach(function (el) {
    var r = el.getBoundingClientRect();
    if (el.tagName.toLowerCase() === 'table') out.tables++;
    if (r.width > 0 && (r.left < left || r.right > right))
      fail('wider-than-page', el.tagName.toLowerCase() + (el.id ? '#' + el.id : ''),
           Math.round(r.width) + ' px wide, the page ' + Math.round(right - left));
  });
  document.querySelectorAll('body *').forEach(function (el) {
    var o = getComputedStyle(el).overflowX;
    if ((o === 'auto' || o === 'scroll') && el.tagName.toLowerCase() !== 'pre' && el.scrollWidth > el.clientWidth + 1)
      fail('scrolls-sideways', el.tagName.toLowerCase() + (el.className ? '.' + el.className : ''),
           el.scrollWidth + ' px of content in ' + el.clientWidth);
  });
  var pre = document.createElement('pre');
  pre.id = 'sift-layout';
  pre.textContent = JSON.stringify(out);
  document.body.appendChild(pre);
});
</script>
)JS";

std::string unescape_html_text(std::string s) {
  const std::pair<const char*, const char*> refs[] = {
      {"&lt;", "<"}, {"&gt;", ">"}, {"&quot;", "\""}, {"&amp;", "&"}};
  for (const auto& [from, to] : refs)
    for (auto p = s.find(from); p != std::string::npos; p = s.find(from, p + 1))
      s.replace(p, std::strlen(from), to);
  return s;
}

struct Layout {
  nlohmann::json found;            // what the script wrote
  std::vector<std::string> paths;  // absolute paths in the HTML
  std::vector<std::string> failures() const {
    std::vector<std::string> f = paths;
    for (const auto& x : found["failures"])
      f.push_back(x["kind"].get<std::string>() + " " + x["where"].get<std::string>() + ": " +
                  x["what"].get<std::string>());
    return f;
  }
  std::map<std::string, int> counts() const {
    std::map<std::string, int> c;
    for (const auto& x : found["failures"]) ++c[x["kind"].get<std::string>()];
    if (!paths.empty()) c["absolute-path"] = static_cast<int>(paths.size());
    return c;
  }
};

std::string chromium_flags(const fs::path& profile) {
  return std::string(kChromium) +
         " --headless --no-sandbox --disable-gpu --disable-quic --no-first-run "
         "--disable-background-networking --disable-component-update --disable-sync --user-data-dir=" +
         q(profile);
}

/// The layout check of `page` (see the top of this file); `work` is a scratch folder.
Layout check_layout(const fs::path& page, const fs::path& work) {
  Layout l;
  const std::string html = slurp(page);
  const std::regex abs_path("(/tmp/|/work/|/home/|/root/)[^\"'<> ]*");
  for (auto it = std::sregex_iterator(html.begin(), html.end(), abs_path); it != std::sregex_iterator(); ++it)
    l.paths.push_back("absolute-path: " + it->str());
  std::string copy = html;
  const auto end = copy.rfind("</body>");
  copy.insert(end == std::string::npos ? copy.size() : end, kLayoutScript);
  fs::create_directories(work);
  const fs::path checked = work / "layout-check.html", dom = work / "layout-dom.html",
                 log = work / "layout.log";
  std::ofstream(checked, std::ios::binary) << copy;
  const int raw = std::system(("timeout 120 " + chromium_flags(work / "profile") +
                               " --window-size=1280,900 --dump-dom 'file://" + checked.string() + "' > " +
                               q(dom) + " 2> " + q(log))
                                  .c_str());
  if (!WIFEXITED(raw) || WEXITSTATUS(raw) != 0) {
    l.found = {{"failures", {{{"kind", "chromium"}, {"where", page.string()}, {"what", slurp(log)}}}}};
    return l;
  }
  const std::string out = slurp(dom);
  const auto at = out.find("<pre id=\"sift-layout\">");
  const auto stop = at == std::string::npos ? at : out.find("</pre>", at);
  if (stop == std::string::npos) {
    l.found = {{"failures",
                {{{"kind", "no-result"}, {"where", page.string()}, {"what", "the script wrote nothing"}}}}};
    return l;
  }
  const auto start = at + std::strlen("<pre id=\"sift-layout\">");
  l.found = nlohmann::json::parse(unescape_html_text(out.substr(start, stop - start)));
  return l;
}

std::string joined(const std::vector<std::string>& v) {
  std::string s;
  for (const auto& x : v) s += x + "\n";
  return s;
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
  // The overlays (passing, p per attempt, along-deck of the one near-mesh class 2.5 mm, attempts per
  // metre, partition, parity) and per design passing, p per attempt, along-deck and attempt histogram.
  constexpr int kFigures = 6 + 4 * 3;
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
  const std::string flags = chromium_flags(profile);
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

TEST_F(ReportEndToEnd, LayoutOfTheDemoReport) {
  ASSERT_EQ(fit_status_, 0) << "sift fit on the synthetic runs failed";
  const fs::path html = dir_ / "layout.html";
  const auto r = run("report" + runs_ + " --fit " + q(dir_ / "fit.json") + " -o " + q(html));
  ASSERT_EQ(r.status, 0) << r.err;
  if (!fs::exists(kChromium)) GTEST_SKIP() << kChromium << " is absent: the layout check is skipped";
  const auto l = check_layout(html, dir_ / "layout-demo");
  EXPECT_TRUE(l.failures().empty()) << joined(l.failures());
  // It looked at something: every figure, their markers (three designs of four classes at least) and
  // the tables.
  EXPECT_EQ(l.found.value("figures", 0), 18);
  EXPECT_GT(l.found.value("markers", 0), 3 * 4 * 4);
  EXPECT_GE(l.found.value("tables", 0), 4);
}

TEST_F(ReportEndToEnd, LayoutOfTheCommittedStudyReport) {
  const fs::path html = fs::path(SIFT_SOURCE_DIR) / "data/studies/aperture-shape/report.html";
  ASSERT_TRUE(fs::exists(html)) << html;
  if (!fs::exists(kChromium)) GTEST_SKIP() << kChromium << " is absent: the layout check is skipped";
  const auto l = check_layout(html, dir_ / "layout-study");
  EXPECT_TRUE(l.failures().empty()) << joined(l.failures());
  EXPECT_GT(l.found.value("figures", 0), 10);
  EXPECT_GT(l.found.value("markers", 0), 7 * 8);
}

// The check itself: a page with one of each fault must be failed for each (a check that passes
// everything would pass the reports above too).
TEST_F(ReportEndToEnd, LayoutCheckFindsEachFault) {
  if (!fs::exists(kChromium)) GTEST_SKIP() << kChromium << " is absent: the layout check is skipped";
  const fs::path html = dir_ / "faulty.html";
  std::ofstream(html)
      << R"HTML(<!DOCTYPE html><html><head><style>body { max-width: 800px; margin: 0 auto; }</style>
</head><body><p>run /tmp/run.h5</p>
<figure id="fig-1" data-figure="bad" data-markers="3"><svg viewBox="0 0 600 400" width="600" height="400">
<path class="gridline" d="M50,350 L550,350"/><path class="gridline" d="M50,50 L50,350"/>
<path class="gridline" d="M550,50 L550,350"/><path class="gridline" d="M50,50 L550,50"/>
<g id="f1-gnuplot_plot_1"><use transform="translate(100,300) scale(4.5)" color="rgb(0,114,178)"/>
<use transform="translate(500,100) scale(4.5)" color="rgb(0,114,178)"/></g>
<g id="f1-gnuplot_plot_2"><path d="M60,340 L480,80 L530,60"/></g>
<polygon fill="#FFFFFF" points="400,60 540,60 540,160 400,160"/>
<g id="f1-gnuplot_plot_1-2"><use transform="translate(420,80) scale(4.5)" color="rgb(0,114,178)"/></g>
</svg></figure>
<figure id="fig-2" data-figure="unmarked"><svg viewBox="0 0 100 100"><path class="gridline" d="M10,10 L90,90"/></svg>
</figure>
<table id="wide"><tr><td style="min-width: 1500px">wide</td></tr></table>
</body></html>)HTML";
  const auto l = check_layout(html, dir_ / "layout-faulty");
  const auto c = l.counts();
  EXPECT_EQ(c.count("absolute-path"), 1u) << joined(l.failures());
  EXPECT_EQ(c.count("key-over-marker"), 1u) << joined(l.failures());
  EXPECT_EQ(c.count("key-over-curve"), 1u) << joined(l.failures());
  EXPECT_EQ(c.count("markers-missing"), 1u) << joined(l.failures());  // 2 of 3 drawn
  EXPECT_EQ(c.count("no-marker-count"), 1u) << joined(l.failures());
  EXPECT_EQ(c.count("wider-than-page"), 1u) << joined(l.failures());
  EXPECT_EQ(c.count("marker-outside-plot"), 0u) << joined(l.failures());
  EXPECT_EQ(l.found.value("markers", 0), 2) << "the key's own sample is not a data marker";
}

}  // namespace
