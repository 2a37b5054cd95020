#include "sift/calibration/data_set.hpp"

#include <algorithm>

namespace sift::calibration {

DesignData from_measured(const core::MeasuredDesign& m, const std::string& source) {
  DesignData d;
  d.name = m.design.name;
  d.source = source;
  d.design = m.design;
  d.feed = m.feed;
  d.segments = std::max(1, m.segments);
  d.observed = m.passing;
  return d;
}

std::vector<DesignData> load_csv(const std::string& path) {
  std::vector<DesignData> out;
  for (const auto& m : core::read_measured_csv(path)) out.push_back(from_measured(m, path));
  return out;
}

}  // namespace sift::calibration
