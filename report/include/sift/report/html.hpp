#pragma once
// HTML assembly: one self-contained page (inline CSS and SVG, no script, nothing fetched) from the
// gathered data, the figure specifications and the SVG gnuplot drew for each.
#include <string>
#include <string_view>
#include <vector>

#include "sift/report/data.hpp"
#include "sift/report/figures.hpp"

namespace sift::report {

/// Text for HTML element content and quoted attribute values: & < > " ' as character references.
std::string html_escape(std::string_view text);

/// A gnuplot SVG document made ready to inline: the XML prolog and doctype removed, every id (and every
/// reference to one: href="#id", url(#id)) prefixed with `prefix` so that several figures on one page
/// never share an id, and the document <title> replaced by `title` (escaped).
std::string inline_svg(std::string_view svg, const std::string& prefix, const std::string& title);

/// The whole report page. `svgs[i]` is the drawing of `figures[i]` (as gnuplot wrote it).
std::string assemble_html(const ReportData& data, const std::vector<Figure>& figures,
                          const std::vector<std::string>& svgs);

}  // namespace sift::report
