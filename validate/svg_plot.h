// A small line-plot writer (SVG 1.1, no dependencies): one polyline with markers per series,
// linear axes with "nice" ticks, a legend. Non-finite points break a line.
#pragma once

#include <string>
#include <vector>

namespace ringsim {

struct PlotSeries {
  std::string name;
  std::vector<double> x, y;
};

struct PlotOptions {
  std::string title, x_label, y_label;
  int width_px = 640;   // [200, 4000]
  int height_px = 400;  // [150, 4000]
  bool y_from_zero = true;
};

std::string LinePlotSvg(const std::vector<PlotSeries>& series, const PlotOptions& options);

// Ticks covering [lo, hi] with a 1-2-5 step, about `target` of them.
std::vector<double> NiceTicks(double lo, double hi, int target = 6);

}  // namespace ringsim
