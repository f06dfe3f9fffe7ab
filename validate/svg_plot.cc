#include "validate/svg_plot.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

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

const char* kColours[] = {"#1f77b4", "#d62728", "#2ca02c", "#ff7f0e", "#9467bd", "#8c564b", "#17becf"};

}  // namespace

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

std::string LinePlotSvg(const std::vector<PlotSeries>& series, const PlotOptions& o) {
  const double left = 70, right = 150, top = 36, bottom = 50;
  const double w = o.width_px, h = o.height_px;
  double x_lo = std::numeric_limits<double>::infinity(), x_hi = -x_lo, y_lo = x_lo, y_hi = -x_lo;
  for (const auto& s : series) {
    for (size_t i = 0; i < s.x.size() && i < s.y.size(); ++i) {
      if (!std::isfinite(s.x[i]) || !std::isfinite(s.y[i])) continue;
      x_lo = std::min(x_lo, s.x[i]);
      x_hi = std::max(x_hi, s.x[i]);
      y_lo = std::min(y_lo, s.y[i]);
      y_hi = std::max(y_hi, s.y[i]);
    }
  }
  if (!std::isfinite(x_lo)) x_lo = 0, x_hi = 1, y_lo = 0, y_hi = 1;
  if (o.y_from_zero) y_lo = std::min(0.0, y_lo);
  if (x_hi <= x_lo) x_hi = x_lo + 1;
  if (y_hi <= y_lo) y_hi = y_lo + 1;
  const auto xt = NiceTicks(x_lo, x_hi), yt = NiceTicks(y_lo, y_hi);
  x_lo = std::min(x_lo, xt.front());
  x_hi = std::max(x_hi, xt.back());
  y_lo = std::min(y_lo, yt.front());
  y_hi = std::max(y_hi, yt.back());
  auto px = [&](double x) { return left + (x - x_lo) / (x_hi - x_lo) * (w - left - right); };
  auto py = [&](double y) { return h - bottom - (y - y_lo) / (y_hi - y_lo) * (h - top - bottom); };
  std::string svg = "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" + Fmt(w) + "\" height=\"" +
                    Fmt(h) + "\" viewBox=\"0 0 " + Fmt(w) + " " + Fmt(h) +
                    "\" font-family=\"sans-serif\" font-size=\"12\">\n";
  svg += "<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n";
  svg += "<text x=\"" + Fmt(w / 2) + "\" y=\"20\" text-anchor=\"middle\" font-size=\"14\">" +
         Escape(o.title) + "</text>\n";
  for (double t : xt) {
    svg += "<line x1=\"" + Fmt(px(t)) + "\" y1=\"" + Fmt(top) + "\" x2=\"" + Fmt(px(t)) + "\" y2=\"" +
           Fmt(h - bottom) + "\" stroke=\"#ddd\"/>\n";
    svg += "<text x=\"" + Fmt(px(t)) + "\" y=\"" + Fmt(h - bottom + 16) + "\" text-anchor=\"middle\">" +
           Fmt(t) + "</text>\n";
  }
  for (double t : yt) {
    svg += "<line x1=\"" + Fmt(left) + "\" y1=\"" + Fmt(py(t)) + "\" x2=\"" + Fmt(w - right) + "\" y2=\"" +
           Fmt(py(t)) + "\" stroke=\"#ddd\"/>\n";
    svg += "<text x=\"" + Fmt(left - 6) + "\" y=\"" + Fmt(py(t) + 4) + "\" text-anchor=\"end\">" + Fmt(t) +
           "</text>\n";
  }
  svg += "<rect x=\"" + Fmt(left) + "\" y=\"" + Fmt(top) + "\" width=\"" + Fmt(w - left - right) +
         "\" height=\"" + Fmt(h - top - bottom) + "\" fill=\"none\" stroke=\"black\"/>\n";
  svg += "<text x=\"" + Fmt((left + w - right) / 2) + "\" y=\"" + Fmt(h - 12) + "\" text-anchor=\"middle\">" +
         Escape(o.x_label) + "</text>\n";
  svg += "<text transform=\"translate(16," + Fmt((top + h - bottom) / 2) +
         ") rotate(-90)\" text-anchor=\"middle\">" + Escape(o.y_label) + "</text>\n";
  for (size_t k = 0; k < series.size(); ++k) {
    const auto& s = series[k];
    const std::string colour = kColours[k % (sizeof(kColours) / sizeof(kColours[0]))];
    std::string path;
    bool pen = false;
    for (size_t i = 0; i < s.x.size() && i < s.y.size(); ++i) {
      if (!std::isfinite(s.x[i]) || !std::isfinite(s.y[i])) {
        pen = false;
        continue;
      }
      path += (pen ? " L" : " M") + Fmt(px(s.x[i])) + " " + Fmt(py(s.y[i]));
      pen = true;
      svg += "<circle cx=\"" + Fmt(px(s.x[i])) + "\" cy=\"" + Fmt(py(s.y[i])) + "\" r=\"3\" fill=\"" +
             colour + "\"/>\n";
    }
    if (!path.empty()) {
      svg += "<path d=\"" + path + "\" fill=\"none\" stroke=\"" + colour + "\" stroke-width=\"1.5\"/>\n";
    }
    const double ly = top + 14 + 18 * k;
    svg += "<line x1=\"" + Fmt(w - right + 10) + "\" y1=\"" + Fmt(ly - 4) + "\" x2=\"" + Fmt(w - right + 30) +
           "\" y2=\"" + Fmt(ly - 4) + "\" stroke=\"" + colour + "\" stroke-width=\"2\"/>\n";
    svg += "<text x=\"" + Fmt(w - right + 35) + "\" y=\"" + Fmt(ly) + "\">" + Escape(s.name) + "</text>\n";
  }
  svg += "</svg>\n";
  return svg;
}

}  // namespace ringsim
