#include "validate/svg_plot.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <limits>
#include <utility>

namespace ringsim {
namespace {

std::string Escape(const std::string& s) {
  std::string out;
  for (char c : s) {
    if (c == '<') out += "&lt;";
    else if (c == '>') out += "&gt;";
    else if (c == '&') out += "&amp;";
    else out += c;
  }
  return out;
}

std::string Fmt(double v) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%.4g", v);
  return buf;
}

// Colour-blind-safe hues (Okabe-Ito), one per family; the rest for other names by hash.
struct FamilyStyle {
  const char* family;
  const char* colour;
  const char* shape;  // circle | square | triangle | diamond
};
constexpr FamilyStyle kFamilies[] = {{"ring", "#0072b2", "circle"},
                                     {"apriltag", "#e69f00", "square"},
                                     {"aruco", "#009e73", "triangle"},
                                     {"checkerboard", "#d55e00", "diamond"}};
constexpr const char* kOtherColours[] = {"#cc79a7", "#56b4e9", "#000000", "#8c564b", "#999933"};

const FamilyStyle* FamilyOf(const std::string& name) {
  for (const auto& f : kFamilies) {
    if (name.rfind(f.family, 0) == 0) return &f;
  }
  return nullptr;
}

std::string MarkerShape(const std::string& shape, double x, double y, const std::string& colour) {
  const std::string stroke = "\" fill=\"white\" stroke=\"" + colour + "\" stroke-width=\"1.5\"/>\n";
  if (shape == "square") {
    return "<rect x=\"" + Fmt(x - 3.5) + "\" y=\"" + Fmt(y - 3.5) + "\" width=\"7\" height=\"7" + stroke;
  }
  if (shape == "triangle") {
    return "<path d=\"M" + Fmt(x) + " " + Fmt(y - 4.5) + " L" + Fmt(x + 4) + " " + Fmt(y + 3) + " L" +
           Fmt(x - 4) + " " + Fmt(y + 3) + " Z" + stroke;
  }
  if (shape == "diamond") {
    return "<path d=\"M" + Fmt(x) + " " + Fmt(y - 4.5) + " L" + Fmt(x + 4.5) + " " + Fmt(y) + " L" + Fmt(x) +
           " " + Fmt(y + 4.5) + " L" + Fmt(x - 4.5) + " " + Fmt(y) + " Z" + stroke;
  }
  return "<circle cx=\"" + Fmt(x) + "\" cy=\"" + Fmt(y) + "\" r=\"3.5" + stroke;
}

}  // namespace

std::string SeriesColour(const std::string& name) {
  if (const FamilyStyle* f = FamilyOf(name)) return f->colour;
  uint32_t hash = 2166136261u;  // FNV-1a: the same name, the same colour, in every report
  for (const char c : name) hash = (hash ^ static_cast<uint8_t>(c)) * 16777619u;
  return kOtherColours[hash % (sizeof(kOtherColours) / sizeof(kOtherColours[0]))];
}

std::vector<double> NiceTicks(double lo, double hi, int target) {
  if (!(hi > lo)) return {lo};
  const double raw = (hi - lo) / std::max(1, target);
  const double mag = std::pow(10.0, std::floor(std::log10(raw)));
  double step = mag;
  for (double m : {1.0, 2.0, 5.0, 10.0}) {
    if (m * mag >= raw) {
      step = m * mag;
      break;
    }
  }
  std::vector<double> ticks;
  for (double t = std::ceil(lo / step - 1e-9) * step; t <= hi + step * 1e-9; t += step) {
    ticks.push_back(std::abs(t) < step * 1e-9 ? 0.0 : t);
  }
  return ticks;
}

namespace {

// A line plot's frame: the margins, the data ranges in plotted units (log10 of y on a log
// axis) widened to their ticks, and the mapping to pixels.
struct LinePlotFrame {
  double left = 70, right = 150, top = 36, bottom = 50;
  double w = 0, h = 0;
  bool log_y = false;
  double x_lo = 0, x_hi = 1, y_lo = 0, y_hi = 1;
  std::vector<double> xt, yt;  // ticks; yt in plotted units

  double Y(double y) const { return log_y ? (y > 0 ? std::log10(y) : NAN) : y; }
  double Px(double x) const { return left + (x - x_lo) / (x_hi - x_lo) * (w - left - right); }
  double Py(double y) const { return h - bottom - (y - y_lo) / (y_hi - y_lo) * (h - top - bottom); }
  // The interval of point i of a series, in plotted units; NaN ends when it has none.
  std::pair<double, double> Interval(const PlotSeries& s, size_t i) const {
    if (i >= s.y_lo.size() || i >= s.y_hi.size()) return {NAN, NAN};
    return {Y(s.y_lo[i]), Y(s.y_hi[i])};
  }
};

// Log axis: decided on the positive values, when they span log_y_min_decades or more.
bool UseLogY(const std::vector<PlotSeries>& series, const PlotOptions& o) {
  double pos_lo = std::numeric_limits<double>::infinity(), pos_hi = 0;
  for (const auto& s : series) {
    for (const double y : s.y) {
      if (std::isfinite(y) && y > 0) pos_lo = std::min(pos_lo, y), pos_hi = std::max(pos_hi, y);
    }
  }
  return o.log_y_min_decades > 0 && pos_hi > 0 && std::log10(pos_hi / pos_lo) >= o.log_y_min_decades;
}

LinePlotFrame MakeLinePlotFrame(const std::vector<PlotSeries>& series, const PlotOptions& o) {
  LinePlotFrame f;
  f.w = o.width_px;
  f.h = o.height_px;
  f.log_y = UseLogY(series, o);
  double x_lo = std::numeric_limits<double>::infinity(), x_hi = -x_lo, y_lo = x_lo, y_hi = -x_lo;
  for (const auto& s : series) {
    for (size_t i = 0; i < s.x.size() && i < s.y.size(); ++i) {
      const double y = f.Y(s.y[i]);
      if (!std::isfinite(s.x[i]) || !std::isfinite(y)) continue;
      x_lo = std::min(x_lo, s.x[i]);
      x_hi = std::max(x_hi, s.x[i]);
      y_lo = std::min(y_lo, y);
      y_hi = std::max(y_hi, y);
      // The axis holds the whole interval, so no bar is cut at the frame.
      const auto [lo, hi] = f.Interval(s, i);
      if (std::isfinite(lo) && std::isfinite(hi)) y_lo = std::min(y_lo, lo), y_hi = std::max(y_hi, hi);
    }
  }
  if (!std::isfinite(x_lo)) x_lo = 0, x_hi = 1, y_lo = 0, y_hi = 1;
  if (o.y_from_zero && !f.log_y) y_lo = std::min(0.0, y_lo);
  if (f.log_y) y_lo = std::floor(y_lo), y_hi = std::ceil(y_hi);  // whole decades
  if (x_hi <= x_lo) x_hi = x_lo + 1;
  if (y_hi <= y_lo) y_hi = y_lo + 1;
  f.xt = NiceTicks(x_lo, x_hi);
  if (f.log_y) {
    for (double d = y_lo; d <= y_hi + 1e-9; d += 1) f.yt.push_back(d);
  } else {
    f.yt = NiceTicks(y_lo, y_hi);
  }
  f.x_lo = std::min(x_lo, f.xt.front());
  f.x_hi = std::max(x_hi, f.xt.back());
  f.y_lo = std::min(y_lo, f.yt.front());
  f.y_hi = std::max(y_hi, f.yt.back());
  return f;
}

// The header, title, grid with tick labels, frame and axis labels.
std::string LinePlotAxesSvg(const LinePlotFrame& f, const PlotOptions& o) {
  const double w = f.w, h = f.h, left = f.left, right = f.right, top = f.top, bottom = f.bottom;
  std::string svg = "<svg xmlns=\"http://www.w3.org/2000/svg\" class=\"ringsim-plot\" width=\"" + Fmt(w) + "\" height=\"" +
                    Fmt(h) + "\" viewBox=\"0 0 " + Fmt(w) + " " + Fmt(h) +
                    "\" font-family=\"sans-serif\" font-size=\"12\">\n";
  svg += "<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n";
  svg += "<text x=\"" + Fmt(w / 2) + "\" y=\"20\" text-anchor=\"middle\" font-size=\"14\">" +
         Escape(o.title) + "</text>\n";
  for (double t : f.xt) {
    svg += "<line x1=\"" + Fmt(f.Px(t)) + "\" y1=\"" + Fmt(top) + "\" x2=\"" + Fmt(f.Px(t)) + "\" y2=\"" +
           Fmt(h - bottom) + "\" stroke=\"#ddd\"/>\n";
    svg += "<text x=\"" + Fmt(f.Px(t)) + "\" y=\"" + Fmt(h - bottom + 16) + "\" text-anchor=\"middle\">" +
           Fmt(t) + "</text>\n";
  }
  for (double t : f.yt) {
    svg += "<line x1=\"" + Fmt(left) + "\" y1=\"" + Fmt(f.Py(t)) + "\" x2=\"" + Fmt(w - right) + "\" y2=\"" +
           Fmt(f.Py(t)) + "\" stroke=\"#ddd\"/>\n";
    svg += "<text x=\"" + Fmt(left - 6) + "\" y=\"" + Fmt(f.Py(t) + 4) + "\" text-anchor=\"end\">" +
           Fmt(f.log_y ? std::pow(10.0, t) : t) + "</text>\n";
  }
  svg += "<rect x=\"" + Fmt(left) + "\" y=\"" + Fmt(top) + "\" width=\"" + Fmt(w - left - right) +
         "\" height=\"" + Fmt(h - top - bottom) + "\" fill=\"none\" stroke=\"black\"/>\n";
  svg += "<text x=\"" + Fmt((left + w - right) / 2) + "\" y=\"" + Fmt(h - 12) + "\" text-anchor=\"middle\">" +
         Escape(o.x_label) + "</text>\n";
  svg += "<text transform=\"translate(16," + Fmt((top + h - bottom) / 2) +
         ") rotate(-90)\" text-anchor=\"middle\">" + Escape(o.y_label + (f.log_y ? " (log scale)" : "")) +
         "</text>\n";
  return svg;
}

// Series k of n: its line (dashed unless it is a family's own), interval bars, point
// markers and legend entry.
std::string LineSeriesSvg(const PlotSeries& s, size_t k, size_t n, const LinePlotFrame& f) {
  const FamilyStyle* family = FamilyOf(s.name);
  const std::string colour = SeriesColour(s.name);
  const std::string shape = family ? family->shape : "circle";
  const bool dashed = !family || s.name != family->family;
  const std::string dash = dashed ? "\" stroke-dasharray=\"6 3" : "";
  std::string path, markers, intervals;
  bool pen = false;
  for (size_t i = 0; i < s.x.size() && i < s.y.size(); ++i) {
    const double y = f.Y(s.y[i]);
    if (!std::isfinite(s.x[i]) || !std::isfinite(y)) {
      pen = false;
      continue;
    }
    path += (pen ? " L" : " M") + Fmt(f.Px(s.x[i])) + " " + Fmt(f.Py(y));
    pen = true;
    markers += MarkerShape(shape, f.Px(s.x[i]), f.Py(y), colour);
    const auto [lo, hi] = f.Interval(s, i);
    if (std::isfinite(lo) && std::isfinite(hi)) {
      // Series at the same x are offset a little sideways, so their bars do not hide each other.
      const double xb = f.Px(s.x[i]) + 3.0 * (static_cast<double>(k) - 0.5 * static_cast<double>(n - 1));
      intervals += "<path class=\"interval\" data-name=\"" + Escape(s.name) + "\" d=\"M" + Fmt(xb) + " " +
                   Fmt(f.Py(lo)) + " L" + Fmt(xb) + " " + Fmt(f.Py(hi)) + " M" + Fmt(xb - 3) + " " + Fmt(f.Py(lo)) +
                   " L" + Fmt(xb + 3) + " " + Fmt(f.Py(lo)) + " M" + Fmt(xb - 3) + " " + Fmt(f.Py(hi)) + " L" +
                   Fmt(xb + 3) + " " + Fmt(f.Py(hi)) + "\" fill=\"none\" stroke=\"" + colour +
                   "\" stroke-opacity=\"0.7\" stroke-width=\"1.2\"/>\n";
    }
  }
  std::string svg;
  if (!path.empty()) {
    svg += "<path class=\"series\" data-name=\"" + Escape(s.name) + "\" d=\"" + path +
           "\" fill=\"none\" stroke=\"" + colour + "\" stroke-opacity=\"0.85\" stroke-width=\"1.5" + dash +
           "\"/>\n";
  }
  svg += intervals;
  svg += markers;
  const double ly = f.top + 14 + 18 * k;
  const double lx = f.w - f.right;
  svg += "<line x1=\"" + Fmt(lx + 10) + "\" y1=\"" + Fmt(ly - 4) + "\" x2=\"" + Fmt(lx + 30) +
         "\" y2=\"" + Fmt(ly - 4) + "\" stroke=\"" + colour + "\" stroke-width=\"2" + dash + "\"/>\n";
  svg += MarkerShape(shape, lx + 20, ly - 4, colour);
  svg += "<text x=\"" + Fmt(lx + 35) + "\" y=\"" + Fmt(ly) + "\">" + Escape(s.name) + "</text>\n";
  return svg;
}

}  // namespace

std::string LinePlotSvg(const std::vector<PlotSeries>& series, const PlotOptions& o) {
  const LinePlotFrame frame = MakeLinePlotFrame(series, o);
  std::string svg = LinePlotAxesSvg(frame, o);
  for (size_t k = 0; k < series.size(); ++k) svg += LineSeriesSvg(series[k], k, series.size(), frame);
  svg += "</svg>\n";
  return svg;
}

std::string BarChartSvg(const std::vector<std::string>& categories, const std::vector<PlotSeries>& series,
                        const PlotOptions& o) {
  // Series values are read from y (x is not used): y[i] is the value of categories[i].
  const double left = 130, right = 150, top = 36, bottom = 50;
  const double w = o.width_px, h = o.height_px;
  double lo = 0, hi = 0;
  for (const auto& s : series) {
    for (double v : s.y) {
      if (std::isfinite(v)) lo = std::min(lo, v), hi = std::max(hi, v);
    }
  }
  if (hi <= lo) hi = lo + 1;
  const auto ticks = NiceTicks(lo, hi);
  lo = std::min(lo, ticks.front());
  hi = std::max(hi, ticks.back());
  auto px = [&](double v) { return left + (v - lo) / (hi - lo) * (w - left - right); };
  const double group_h = categories.empty() ? 1 : (h - top - bottom) / static_cast<double>(categories.size());
  const double bar_h = series.empty() ? 0 : 0.8 * group_h / static_cast<double>(series.size());
  std::string svg = "<svg xmlns=\"http://www.w3.org/2000/svg\" class=\"ringsim-plot\" width=\"" + Fmt(w) +
                    "\" height=\"" + Fmt(h) + "\" viewBox=\"0 0 " + Fmt(w) + " " + Fmt(h) +
                    "\" font-family=\"sans-serif\" font-size=\"11\">\n";
  svg += "<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n";
  svg += "<text x=\"" + Fmt(w / 2) + "\" y=\"20\" text-anchor=\"middle\" font-size=\"13\">" + Escape(o.title) + "</text>\n";
  for (double t : ticks) {
    svg += "<line x1=\"" + Fmt(px(t)) + "\" y1=\"" + Fmt(top) + "\" x2=\"" + Fmt(px(t)) + "\" y2=\"" +
           Fmt(h - bottom) + "\" stroke=\"#ddd\"/>\n";
    svg += "<text x=\"" + Fmt(px(t)) + "\" y=\"" + Fmt(h - bottom + 15) + "\" text-anchor=\"middle\">" + Fmt(t) + "</text>\n";
  }
  svg += "<line x1=\"" + Fmt(px(0)) + "\" y1=\"" + Fmt(top) + "\" x2=\"" + Fmt(px(0)) + "\" y2=\"" + Fmt(h - bottom) +
         "\" stroke=\"black\"/>\n";
  svg += "<text x=\"" + Fmt(left + (w - left - right) / 2) + "\" y=\"" + Fmt(h - 12) + "\" text-anchor=\"middle\">" +
         Escape(o.x_label) + "</text>\n";
  for (size_t c = 0; c < categories.size(); ++c) {
    const double y0 = top + group_h * static_cast<double>(c);
    svg += "<text x=\"" + Fmt(left - 6) + "\" y=\"" + Fmt(y0 + group_h / 2 + 4) + "\" text-anchor=\"end\">" +
           Escape(categories[c]) + "</text>\n";
  }
  for (size_t k = 0; k < series.size(); ++k) {
    const std::string colour = SeriesColour(series[k].name);
    svg += "<g class=\"series\" data-name=\"" + Escape(series[k].name) + "\" fill=\"" + colour + "\">\n";
    for (size_t c = 0; c < categories.size() && c < series[k].y.size(); ++c) {
      const double v = series[k].y[c];
      if (!std::isfinite(v)) continue;
      const double y = top + group_h * static_cast<double>(c) + 0.1 * group_h + bar_h * static_cast<double>(k);
      const double x0 = std::min(px(0), px(v)), x1 = std::max(px(0), px(v));
      svg += "<rect x=\"" + Fmt(x0) + "\" y=\"" + Fmt(y) + "\" width=\"" + Fmt(std::max(0.5, x1 - x0)) +
             "\" height=\"" + Fmt(bar_h) + "\"/>\n";
    }
    svg += "</g>\n";
    const double ly = top + 14 * static_cast<double>(k);
    svg += "<rect x=\"" + Fmt(w - right + 12) + "\" y=\"" + Fmt(ly) + "\" width=\"10\" height=\"10\" fill=\"" +
           colour + "\"/>\n<text x=\"" + Fmt(w - right + 28) + "\" y=\"" + Fmt(ly + 9) + "\">" +
           Escape(series[k].name) + "</text>\n";
  }
  svg += "</svg>\n";
  return svg;
}

}  // namespace ringsim
