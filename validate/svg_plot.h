// A small line-plot writer (SVG 1.1, no dependencies): one polyline with markers per series,
// linear axes with "nice" ticks (or a log10 y axis), a legend. Non-finite points break a line.
// A series may carry an interval per point (y_lo, y_hi: a 95 % interval), drawn as a
// vertical bar with caps in the series' colour (class="interval").
//
// Series styles follow the series NAME, not its position, so a marker keeps its colour in
// every report: the family a name starts with picks colour and marker shape (ring blue
// circle, apriltag orange square, aruco green triangle, checkerboard red diamond; other names
// a colour from a hash of the name); a name that is more than the family ("ring_paper") is
// dashed. Markers are hollow and lines slightly transparent, so overlapping series stay
// visible. The SVG carries class="ringsim-plot" and each series path class="series" and
// data-name, for tools (and the browser test) that check what was drawn.
#pragma once

#include <string>
#include <vector>

namespace ringsim {

struct PlotSeries {
  std::string name;
  std::vector<double> x, y;
  // Optional interval of each point (same length as y, or empty: none); a non-finite end
  // draws no bar for that point.
  std::vector<double> y_lo, y_hi;
};

struct PlotOptions {
  std::string title, x_label, y_label;
  int width_px = 640;   // [200, 4000]
  int height_px = 400;  // [150, 4000]
  bool y_from_zero = true;
  // A log10 y axis when the positive y values span at least this many decades (points <= 0
  // are then left out); <= 0: always linear. Errors that span decades use 2.
  double log_y_min_decades = 0;
};

// The colour (#rrggbb) of a series name, as LinePlotSvg draws it (tables use it too).
std::string SeriesColour(const std::string& name);

std::string LinePlotSvg(const std::vector<PlotSeries>& series, const PlotOptions& options);

// Grouped horizontal bars: one group per category (top to bottom), one bar per series in
// it, coloured as LinePlotSvg colours the series' name; values may be negative (bars left
// of zero). Non-finite values draw no bar. Uses title, x_label (the value axis) and size.
std::string BarChartSvg(const std::vector<std::string>& categories, const std::vector<PlotSeries>& series,
                        const PlotOptions& options);

// Ticks covering [lo, hi] with a 1-2-5 step, about `target` of them.
std::vector<double> NiceTicks(double lo, double hi, int target = 6);

}  // namespace ringsim
