#include "validate/error_budget_report.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace ringsim {
namespace {

std::string Num(double v, int digits = 3) {
  if (!std::isfinite(v)) return "-";
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%.*g", digits, v);
  return buf;
}

std::string Interval(const ErrorBudgetShare& s) {
  if (!std::isfinite(s.alone_lo)) return "-";
  return "[" + Num(s.alone_lo) + ", " + Num(s.alone_hi) + "]";
}

// "5 of 11 (translation), 3 of 11 (rotation), 6 of 11 (either)".
std::string ResolvedCounts(const ErrorBudgetDetector& d) {
  int t = 0, r = 0, either = 0;
  for (const ErrorBudgetSource& s : d.sources) {
    t += s.translation_mm.Resolved();
    r += s.rotation_deg.Resolved();
    either += s.translation_mm.Resolved() || s.rotation_deg.Resolved();
  }
  const std::string n = std::to_string(d.sources.size());
  return std::to_string(t) + " of " + n + " in translation, " + std::to_string(r) + " of " + n +
         " in rotation, " + std::to_string(either) + " of " + n + " in either";
}

std::string DetectorSection(const std::string& name, const ErrorBudgetDetector& d) {
  std::string md = "### " + name + "\n\nResolved: " + ResolvedCounts(d) + ".\n\n";
  md += "| source | alone t [mm] | 95 % interval t | t | alone r [deg] | 95 % interval r | r | pairs | "
        "marginal t [mm] | share t |\n|---|---|---|---|---|---|---|---|---|---|\n";
  for (const ErrorBudgetSource& s : d.sources) {
    const ErrorBudgetShare& t = s.translation_mm;
    const ErrorBudgetShare& r = s.rotation_deg;
    md += "| " + s.source + " | " + Num(t.alone) + " | " + Interval(t) + " | " + ResolvedWord(t) + " | " +
          Num(r.alone) + " | " + Interval(r) + " | " + ResolvedWord(r) + " | " +
          (t.alone_pairs > 0 ? std::to_string(t.alone_pairs) : "unpaired") + " | " + Num(t.marginal) + " | " +
          Num(t.share, 2) + " |\n";
  }
  const ErrorBudgetTotal& tt = d.total_translation_mm;
  const ErrorBudgetTotal& tr = d.total_rotation_deg;
  md += "| **ideal -> lab** | " + Num(tt.ideal_mean) + " -> " + Num(tt.lab_mean) + " | | | " + Num(tr.ideal_mean) +
        " -> " + Num(tr.lab_mean) + " | | | | | interaction " + Num(tt.interaction, 2) + " |\n\n";
  md += "| condition | detection rate | posed | flips | mean t [mm] | mean r [deg] |\n|---|---|---|---|---|---|\n";
  for (const auto& [condition, c] : d.conditions) {
    md += "| " + condition + " | " + Num(c.detection_rate) + " | " + std::to_string(c.posed) + " | " +
          std::to_string(c.flips) + " | " + Num(c.translation_mm.mean) + " | " + Num(c.rotation_deg.mean) + " |\n";
  }
  return md + "\n";
}

// One panel of the plot: the stack and the whiskers of one error kind, `width` px wide at x0.
struct Panel {
  double x0 = 0, width = 0;
  std::string unit;
};

const char* const kColors[] = {"#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd", "#8c564b",
                               "#e377c2", "#7f7f7f", "#bcbd22", "#17becf", "#393b79", "#637939"};

std::string Rect(double x, double y, double w, double h, const std::string& fill, double opacity) {
  char buf[200];
  std::snprintf(buf, sizeof(buf), "<rect x=\"%.1f\" y=\"%.1f\" width=\"%.1f\" height=\"%.1f\" fill=\"%s\" "
                "fill-opacity=\"%.2f\" stroke=\"#333\" stroke-width=\"0.5\"/>\n", x, y, std::max(0.0, w), h,
                fill.c_str(), opacity);
  return buf;
}

std::string Line(double x1, double y1, double x2, double y2, const std::string& style) {
  char buf[200];
  std::snprintf(buf, sizeof(buf), "<line x1=\"%.1f\" y1=\"%.1f\" x2=\"%.1f\" y2=\"%.1f\" %s/>\n", x1, y1, x2, y2,
                style.c_str());
  return buf;
}

std::string Text(double x, double y, const std::string& text, const std::string& anchor = "start") {
  char buf[64];
  std::snprintf(buf, sizeof(buf), "<text x=\"%.1f\" y=\"%.1f\" text-anchor=\"", x, y);
  return buf + anchor + "\" font-size=\"11\">" + text + "</text>\n";
}

const ErrorBudgetShare& Kind(const ErrorBudgetSource& s, bool rotation) {
  return rotation ? s.rotation_deg : s.translation_mm;
}

// The stacked bar (ideal, then each source's alone above 0) and the lab's mean as a tick.
std::string StackSvg(const ErrorBudgetDetector& d, bool rotation, const Panel& p, double y) {
  const ErrorBudgetTotal& total = rotation ? d.total_rotation_deg : d.total_translation_mm;
  double top = std::isfinite(total.ideal_mean) ? total.ideal_mean : 0;
  for (const ErrorBudgetSource& s : d.sources) top += std::max(0.0, Kind(s, rotation).alone);
  top = std::max({top, total.lab_mean, 1e-9}) * 1.05;
  const double scale = p.width / top;
  std::string svg = Text(p.x0, y - 6, rotation ? "rotation error [deg]" : "translation error [mm]");
  double at = p.x0;
  if (std::isfinite(total.ideal_mean)) {
    svg += Rect(at, y, total.ideal_mean * scale, 24, "#cccccc", 1);
    at += total.ideal_mean * scale;
  }
  for (size_t i = 0; i < d.sources.size(); ++i) {
    const ErrorBudgetShare& k = Kind(d.sources[i], rotation);
    if (!(k.alone > 0)) continue;
    svg += Rect(at, y, k.alone * scale, 24, kColors[i % 12], k.Resolved() ? 1 : 0.3);
    at += k.alone * scale;
  }
  if (std::isfinite(total.lab_mean)) {
    const double x = p.x0 + total.lab_mean * scale;
    svg += Line(x, y - 4, x, y + 28, "stroke=\"black\" stroke-width=\"2\"");
    svg += Text(x, y + 40, "lab " + Num(total.lab_mean), "middle");
  }
  svg += Text(p.x0, y + 40, "0");
  svg += Text(p.x0 + p.width, y + 40, Num(top) + " " + p.unit, "end");
  return svg;
}

// Each source's alone with its interval, one row per source, about a zero line.
std::string WhiskersSvg(const ErrorBudgetDetector& d, bool rotation, const Panel& p, double y, double row) {
  double span = 1e-9;
  for (const ErrorBudgetSource& s : d.sources) {
    const ErrorBudgetShare& k = Kind(s, rotation);
    for (double v : {k.alone, k.alone_lo, k.alone_hi}) {
      if (std::isfinite(v)) span = std::max(span, std::abs(v));
    }
  }
  span *= 1.1;
  const double mid = p.x0 + p.width / 2, scale = p.width / (2 * span);
  std::string svg = Line(mid, y, mid, y + row * d.sources.size(), "stroke=\"#999\" stroke-dasharray=\"3,3\"");
  svg += Text(p.x0, y + row * d.sources.size() + 14, "-" + Num(span));
  svg += Text(p.x0 + p.width, y + row * d.sources.size() + 14, "+" + Num(span) + " " + p.unit, "end");
  for (size_t i = 0; i < d.sources.size(); ++i) {
    const ErrorBudgetShare& k = Kind(d.sources[i], rotation);
    const double cy = y + row * (i + 0.5);
    if (std::isfinite(k.alone_lo)) {
      svg += Line(mid + k.alone_lo * scale, cy, mid + k.alone_hi * scale, cy,
                  "stroke=\"" + std::string(kColors[i % 12]) + "\" stroke-width=\"3\"" +
                      (k.Resolved() ? "" : " stroke-opacity=\"0.35\""));
    }
    if (std::isfinite(k.alone)) svg += Rect(mid + k.alone * scale - 2, cy - 5, 4, 10, "black", 1);
  }
  return svg;
}

std::string DetectorSvg(const std::string& name, const ErrorBudgetDetector& d) {
  const double row = 18, label_w = 130, panel_w = 300, gap = 40;
  const double whisk_y = 110, height = whisk_y + row * d.sources.size() + 30;
  const double width = label_w + 2 * panel_w + gap + 20;
  char head[200];
  std::snprintf(head, sizeof(head), "<svg xmlns=\"http://www.w3.org/2000/svg\" class=\"ringsim-plot\" width=\"%.0f\" height=\"%.0f\" "
                "font-family=\"sans-serif\">\n", width, height);
  std::string svg = head;
  svg += "<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n";
  svg += Text(10, 18, "Error budget, " + name + ": ideal lab + what each source adds alone (pale: not resolved)");
  const Panel t{label_w, panel_w, "mm"}, r{label_w + panel_w + gap, panel_w, "deg"};
  svg += StackSvg(d, false, t, 46) + StackSvg(d, true, r, 46);
  svg += Text(10, 66, "stack");
  for (size_t i = 0; i < d.sources.size(); ++i) {
    svg += Rect(10, whisk_y + row * i + 4, 10, 10, kColors[i % 12], 1);
    svg += Text(24, whisk_y + row * (i + 0.5) + 4, d.sources[i].source);
  }
  svg += Text(label_w, whisk_y - 8, "alone and its 95 % interval");
  svg += WhiskersSvg(d, false, t, whisk_y, row) + WhiskersSvg(d, true, r, whisk_y, row);
  return svg + "</svg>\n";
}

}  // namespace

std::string ResolvedWord(const ErrorBudgetShare& share) {
  if (!std::isfinite(share.alone_lo) || !std::isfinite(share.alone_hi)) return "-";
  return share.Resolved() ? "resolved" : "not resolved";
}

std::string ErrorBudgetReportMarkdown(const ErrorBudget& budget) {
  std::string md = "## Error budget\n\n";
  md += "Errors against the " + std::string(budget.reference == "arm" ? "arm-reported pose" : "true pose") +
        " (flips left out). *alone*: mean error with only this source on minus the ideal lab's, with its 95 % "
        "percentile bootstrap interval over frames (2000 resamples; *pairs*: frames shared by the two conditions "
        "and resampled as pairs, else the conditions are resampled apart); a source whose interval holds 0 is "
        "*not resolved*. *marginal*: the whole lab's mean minus the lab without this source; *share*: this "
        "source's part of the lab's excess variance (rms² of only-this minus ideal, over rms² of the lab minus "
        "ideal).\n\n";
  for (const auto& [name, d] : budget.detectors) md += DetectorSection(name, d);
  return md;
}

std::vector<ErrorBudgetPlot> ErrorBudgetPlots(const ErrorBudget& budget) {
  std::vector<ErrorBudgetPlot> plots;
  for (const auto& [name, d] : budget.detectors) {
    plots.push_back({"error_budget_" + name + ".svg", DetectorSvg(name, d),
                     "Error budget of " + name + ": the ideal lab's mean error (grey) with each source's added "
                     "error stacked on it (only that source on, minus the ideal; sources that add less than "
                     "nothing are left out of the stack, pale ones are not resolved), the whole lab's measured "
                     "mean as a black tick; below, each source's added error (black) and its 95 % bootstrap "
                     "interval over frames. Translation left, rotation right."});
  }
  return plots;
}

}  // namespace ringsim
