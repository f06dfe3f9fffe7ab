#include "validate/report.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <map>
#include <functional>
#include <memory>
#include <set>

#include "core/config.h"
#include "core/error.h"
#include "core/file_io.h"
#include "core/json_io.h"
#include "core/marker_geometry.h"
#include "core/rng.h"
#include "validate/error_budget_report.h"
#include "validate/experiment.h"
#include "validate/frame_rows.h"
#include "validate/paper_tables.h"
#include "validate/report_html.h"
#include "validate/report_text.h"
#include "validate/summary.h"
#include "validate/svg_plot.h"

namespace ringsim {

std::string ReportNumber(double v, int digits) {
  if (!std::isfinite(v)) return "-";
  char buf[40];
  std::snprintf(buf, sizeof(buf), "%.*g", digits, v);
  return buf;
}

namespace {

std::string Fmt(double v, int digits = 3) { return ReportNumber(v, digits); }

// The axis a plot runs along: the first of these that varies over the points.
std::string VaryingAxis(const Summary& summary, const std::vector<std::string>& axes) {
  for (const auto& axis : axes) {
    std::set<double> values;
    for (const auto& [name, d] : summary.detectors) {
      for (const SummaryPoint& p : d.points) {
        const double v = SweepAxisValue(p.values, axis);
        if (std::isfinite(v)) values.insert(v);
      }
    }
    if (values.size() > 1) return axis;
  }
  return "";
}

// One series per detector: y(point) averaged over the points sharing the x value.
using PointFigure = std::function<double(const SummaryBucket&)>;
std::vector<PlotSeries> SeriesAlong(const std::map<std::string, DetectorSummary>& detectors, const std::string& axis,
                                    const PointFigure& y) {
  std::vector<PlotSeries> out;
  for (const auto& [name, d] : detectors) {
    std::map<double, std::pair<double, int>> acc;
    for (const SummaryPoint& p : d.points) {
      const double x = SweepAxisValue(p.values, axis);
      const double v = y(p.stats);
      if (!std::isfinite(x)) continue;
      auto& a = acc[x];
      if (std::isfinite(v)) {
        a.first += v;
        a.second += 1;
      }
    }
    PlotSeries s;
    s.name = name;
    for (const auto& [x, a] : acc) {
      s.x.push_back(x);
      s.y.push_back(a.second ? a.first / a.second : NAN);
    }
    out.push_back(s);
  }
  return out;
}


bool HasRingShapes(const Summary& summary) {
  for (const auto& [name, d] : summary.detectors) {
    if (d.overall.ring_shapes) return true;
  }
  return false;
}

bool HasRingDetector(const Summary& summary) {
  for (const auto& [name, d] : summary.detectors) {
    if (d.family == "ring") return true;
  }
  return false;
}

// Paper 5.1: h per ring and delta-phi against u/v, from the summary's ring_shapes.
std::string RingShapesMarkdown(const Summary& summary) {
  if (!HasRingDetector(summary)) return "";
  std::string md = "## Ring shapes (paper section 5.1, Figs. 6 and 7)\n\n";
  if (!HasRingShapes(summary)) {
    return md + "The ring detector reported no ring shapes (MarkerDetection::ring_shapes was empty on "
                "every frame), so h and delta-phi are not shown.\n\n";
  }
  for (const auto& [name, d] : summary.detectors) {
    if (!d.overall.ring_shapes) continue;
    const RingShapesSummary& rs = *d.overall.ring_shapes;
    md += "### " + name + "\n\n";
    md += "| ring | h mean | h min | h max | delta-phi mean [deg] | delta-phi p95 | u/v mean |\n|---|---|---|---|---|---|---|\n";
    for (size_t k = 0; k < rs.rings.size(); ++k) {
      const RingShapeStats& v = rs.rings[k];
      md += "| " + std::string(1, static_cast<char>('A' + k)) + " | " + Fmt(v.h.mean, 4) + " | " + Fmt(v.h.min, 4) +
            " | " + Fmt(v.h.max, 4) + " | " + Fmt(v.delta_phi_deg.mean) + " | " + Fmt(v.delta_phi_deg.p95) + " | " +
            Fmt(v.u_over_v.mean, 4) + " |\n";
    }
    const double h_min = rs.h.min, h_max = rs.h.max;
    md += "\nAll rings: h from " + Fmt(h_min, 4) + " to " + Fmt(h_max, 4) + ", mean " + Fmt(rs.h.mean, 4) +
          " (theoretical value 2; the paper accepts 1.55-2 for a valid detection).";
    // h = 2 is the printed ratio, so a measured h scatters about 2 and the band's upper end
    // is crossed by half the readings of a perfect detector: only a mean off 2 by more than
    // kHExpectedTolerance, or rings below the paper's floor, are worth a reader's attention.
    constexpr double kHExpectedTolerance = 0.05;  // relative, of the theoretical 2
    if (std::isfinite(rs.h.mean) && std::abs(rs.h.mean / 2.0 - 1.0) > kHExpectedTolerance) {
      md += " **The mean h is more than 5 % from the theoretical 2.**";
    } else if (std::isfinite(h_min) && h_min < 1.55) {
      md += " **Some rings measure h below the paper's floor of 1.55.**";
    } else if (std::isfinite(h_max) && h_max > 2.0) {
      md += " Readings just above 2 are the expected scatter about the theoretical value.";
    }
    const double fraction = rs.rule_fraction;
    if (std::isfinite(fraction)) {
      md += " Paper rule \"u/v > 1.2 implies delta-phi < 3 deg\": holds for " +
            std::to_string(rs.rule_delta_phi_below_3_deg) + " of " + std::to_string(rs.rule_n) + " rings (" +
            Fmt(100 * fraction) + " %).";
      if (fraction < 0.95) md += " **This disagrees with the paper's rule.**";
    }
    md += "\n\n";
    // Per sweep point (exposure for Fig. 6, tilt for Fig. 7): the mean over rings A..E.
    md += "| point | values | rings measured | h mean | h A | h E | u/v mean | delta-phi mean [deg] |\n|---|---|---|---|---|---|---|---|\n";
    for (const SummaryPoint& p : d.points) {
      if (!p.stats.ring_shapes) continue;
      const RingShapesSummary& ps = *p.stats.ring_shapes;
      std::string values;
      for (const auto& [k, v] : SweptAxes(p.values)) {
        if (k == "width_px" || k == "height_px") continue;
        values += (values.empty() ? "" : " ") + k + "=" + Fmt(v, 4);
      }
      double uv = 0, dphi = 0;
      int n_uv = 0, n_dphi = 0;
      for (const RingShapeStats& v : ps.rings) {
        const double a = v.u_over_v.mean, b = v.delta_phi_deg.mean;
        if (std::isfinite(a)) uv += a, ++n_uv;
        if (std::isfinite(b)) dphi += b, ++n_dphi;
      }
      md += "| " + std::to_string(p.values.point) + " | " + values + " | " + std::to_string(ps.h.n) + " | " +
            Fmt(ps.h.mean, 4) + " | " + Fmt(ps.rings[0].h.mean, 4) + " | " + Fmt(ps.rings[4].h.mean, 4) + " | " +
            Fmt(n_uv ? uv / n_uv : NAN, 4) + " | " + Fmt(n_dphi ? dphi / n_dphi : NAN) + " |\n";
    }
    md += "\n";
    if (!rs.delta_phi_by_u_over_v.empty()) {
      md += "| u/v | rings | delta-phi mean [deg] | delta-phi max [deg] |\n|---|---|---|---|\n";
      for (const DeltaPhiBin& b : rs.delta_phi_by_u_over_v) {
        md += "| " + Fmt(b.u_over_v_from, 3) + "-" + Fmt(b.u_over_v_to, 3) + " | " + std::to_string(b.n) + " | " +
              Fmt(b.delta_phi_mean_deg) + " | " + Fmt(b.delta_phi_max_deg) + " |\n";
      }
      md += "\n";
    }
  }
  return md;
}

}  // namespace

namespace {

// A row's nominal value of a sweep axis (frame_rows.h), NaN when the axis is not swept.
// (height_px is not an axis of the report's tables.)
double AxisValue(const FrameRow& row, const std::string& axis) {
  return axis == "height_px" ? NAN : SweepAxisValue(row.sweep, axis);
}

double SigmaUpperBound95(double sigma, int n) {
  if (n < 2) return NAN;
  // One-sided 95 % upper bound of a normal sample's standard deviation, sigma sqrt(k / chi2),
  // chi2 the 5 % quantile with k = n - 1 degrees of freedom (Wilson-Hilferty, < 1 % off for
  // k >= 10).
  const double k = n - 1, z = -1.6449;
  const double chi2 = k * std::pow(1 - 2 / (9 * k) + z * std::sqrt(2 / (9 * k)), 3);
  return sigma * std::sqrt(k / chi2);
}

}  // namespace

namespace {

// A condition's std95 from fewer readings is too loose to judge a code book by (from 3
// readings it is 4.4 times the sample std); such conditions are listed, not judged.
constexpr int kMinReadingsToJudge = 10;

// The ring rows of one ring-family detector: its frames and the ids they show.
struct RingCodeBookRows {
  std::vector<const FrameRow*> frames;
  std::set<int> ids;
};

// One condition's (or one id's) t errors: decoded minus printed t of each reading.
struct TErrorCell {
  std::string name;
  int frames = 0;
  std::vector<double> errors;
};

struct TErrors {
  std::map<int, TErrorCell> by_point;  // sweep point -> its condition's errors
  std::map<int, TErrorCell> by_id;
  std::vector<double> all;
};

// The id-confusion matrix over every condition; counts the frames decoded as another id.
std::string IdConfusionMarkdown(const RingCodeBookRows& rows, const std::vector<double>& book, int* wrong_out) {
  std::map<int, std::map<int, int>> confusion;  // true id -> decoded id (-1: missed) -> frames
  std::set<int> decoded_ids;
  int wrong = 0, detected = 0;
  for (const FrameRow* r : rows.frames) {
    ++confusion[r->id][r->decoded_id];
    if (r->decoded_id >= 0) decoded_ids.insert(r->decoded_id);
    if (r->decoded_id >= 0 && r->decoded_id != r->id) ++wrong;
    if (r->detected) ++detected;
  }
  for (int id : rows.ids) decoded_ids.insert(id);
  const int frames = static_cast<int>(rows.frames.size());
  std::string md = "**Id-confusion matrix** over every condition: " + std::to_string(frames) + " frames, " +
                   std::to_string(detected) + " decoded as their own id, **" + std::to_string(wrong) +
                   " as another id**, " + std::to_string(frames - detected - wrong) +
                   " missed. Rows: true id (t); columns: decoded id; empty cells are 0.\n\n| true id (t) |";
  std::string rule = "|---|";
  for (int d : decoded_ids) {
    md += " " + std::to_string(d) + " |";
    rule += "---|";
  }
  md += " missed |\n" + rule + "---|\n";
  for (const auto& [id, cells] : confusion) {
    md += "| " + std::to_string(id) + " (" + Fmt(book[id], 2) + ") |";
    for (int d : decoded_ids) {
      const auto it = cells.find(d);
      md += it == cells.end() ? " |" : " " + std::string(d != id ? "**" : "") + std::to_string(it->second) +
                                           (d != id ? "**" : "") + " |";
    }
    const auto missed = cells.find(-1);
    md += " " + (missed == cells.end() ? std::string() : std::to_string(missed->second)) + " |\n";
  }
  *wrong_out = wrong;
  return md + "\n";
}

TErrors CollectTErrors(const RingCodeBookRows& rows, const std::vector<double>& book) {
  TErrors t;
  for (const FrameRow* r : rows.frames) {
    TErrorCell& p = t.by_point[r->sweep.point];
    if (p.name.empty()) {
      for (const char* axis : {"distance_m", "yaw_deg", "pitch_deg", "roll_deg", "exposure_us", "size_mm", "width_px"}) {
        const double v = AxisValue(*r, axis);
        if (std::isfinite(v)) p.name += (p.name.empty() ? "" : " ") + std::string(axis) + "=" + Fmt(v, 4);
      }
    }
    ++p.frames;
    ++t.by_id[r->id].frames;
    if (!std::isfinite(r->ring_t)) continue;
    const double e = r->ring_t - book[r->id];
    p.errors.push_back(e);
    t.by_id[r->id].errors.push_back(e);
    t.all.push_back(e);
  }
  return t;
}

double MaxAbs(const std::vector<double>& values) {
  double max_abs = 0;
  for (double e : values) max_abs = std::max(max_abs, std::abs(e));
  return max_abs;
}

std::string TErrorRow(const std::string& name, const TErrorCell& c) {
  const Stats s = ComputeStats(c.errors);
  std::string out = "| " + name + " | " + std::to_string(c.errors.size()) + " / " + std::to_string(c.frames) + " |";
  if (s.n < 2) return out + " - | - | - | - |\n";
  return out + " " + Fmt(s.mean * 1e3) + " | " + Fmt(s.std * 1e3) + " | " + Fmt(MaxAbs(c.errors) * 1e3) + " | " +
         Fmt((std::abs(s.mean) + 6 * SigmaUpperBound95(s.std, s.n)) * 1e3) + " |\n";
}

// The t error tables per condition and per id.
std::string TErrorTablesMarkdown(const TErrors& t, const std::vector<double>& book) {
  const std::string header =
      " | read / frames | bias [1e-3] | std [1e-3] | max abs [1e-3] | abs bias + 6 std95 [1e-3] |\n"
      "|---|---|---|---|---|---|\n";
  std::string md = "**t error per condition** (each condition pools its frames over the ids; std95 is the "
                   "one-sided 95 % upper bound of the standard deviation from that many frames):\n\n| condition" +
                   header;
  for (const auto& [point, c] : t.by_point) md += TErrorRow(c.name, c);
  md += "\n**t error per id** (over every condition):\n\n| id (t)" + header;
  for (const auto& [id, c] : t.by_id) md += TErrorRow(std::to_string(id) + " (" + Fmt(book[id], 2) + ")", c);
  return md + "\n";
}

// The judged condition with the largest |bias| + 6 std95 (null when none has enough readings);
// counts the conditions left unjudged.
const TErrorCell* WorstCondition(const TErrors& t, int* unjudged) {
  const TErrorCell* worst = nullptr;
  double worst_bound = -1;
  *unjudged = 0;
  for (const auto& [point, c] : t.by_point) {
    const Stats s = ComputeStats(c.errors);
    if (s.n < kMinReadingsToJudge) {
      ++*unjudged;
      continue;
    }
    const double bound = std::abs(s.mean) + 6 * SigmaUpperBound95(s.std, s.n);
    if (bound > worst_bound) {
      worst_bound = bound;
      worst = &c;
    }
  }
  return worst;
}

// One nested code book's row of the capacity table; appends the judged conditions below a
// 6-sigma confusion margin to `failing`. True when the worst condition holds 6 sigma.
bool CodeBookCapacityRow(int n, const Stats& worst, const TErrors& t, std::string* md, std::string* failing) {
  const double sigma95 = SigmaUpperBound95(worst.std, worst.n);
  const double spacing = RingCodeBookSpacing(n);
  const double confusion = (0.7 * spacing - std::abs(worst.mean)) / sigma95;
  const double miss = (0.3 * spacing - std::abs(worst.mean)) / sigma95;
  const bool holds = confusion >= 6;
  int judged = 0, holding = 0, dropping = 0;
  std::string below;
  for (const auto& [point, c] : t.by_point) {
    const Stats s = ComputeStats(c.errors);
    if (s.n < kMinReadingsToJudge) continue;
    ++judged;
    const double sd95 = SigmaUpperBound95(s.std, s.n);
    if ((0.7 * spacing - std::abs(s.mean)) / sd95 >= 6) {
      ++holding;
    } else {
      below += (below.empty() ? "" : "; ") + c.name + " (" + Fmt((0.7 * spacing - std::abs(s.mean)) / sd95, 2) + ")";
    }
    if ((0.3 * spacing - std::abs(s.mean)) / sd95 < 3) ++dropping;
  }
  if (!below.empty()) *failing += "- " + std::to_string(n) + " ids, confusion margin below 6 std95 at: " + below + "\n";
  *md += "| " + std::to_string(n) + " | " + Fmt(spacing, 3) + " | " + Fmt(0.3 * spacing * 1e3) + " | " +
         Fmt(confusion) + " | " + Fmt(miss) + " | " + (holds ? "yes" : "no") + " | " + std::to_string(holding) +
         " of " + std::to_string(judged) + " | " + std::to_string(dropping) + " |\n";
  return holds;
}

// Which nested code books the worst condition's t error leaves a 6-sigma margin.
std::string CapacityMarkdown(const TErrors& t, const TErrorCell& worst, int unjudged, int wrong,
                             size_t book_size) {
  const Stats ws = ComputeStats(worst.errors);
  const double sigma95 = SigmaUpperBound95(ws.std, ws.n);
  std::string md =
      "**Capacity.** Worst condition: " + worst.name + " (bias " + Fmt(ws.mean * 1e3) + "e-3, std " +
      Fmt(ws.std * 1e3) + "e-3, std95 " + Fmt(sigma95 * 1e3) + "e-3 over " + std::to_string(ws.n) +
      " readings); largest |t error| over all " + std::to_string(t.all.size()) + " readings " +
      Fmt(MaxAbs(t.all) * 1e3) + "e-3" +
      (unjudged ? "; " + std::to_string(unjudged) + " condition(s) with fewer than " +
                      std::to_string(kMinReadingsToJudge) + " readings are not judged"
                : std::string()) +
      ". A nested code book of spacing s decoded with the default preset's rule, max_t_error = "
      "0.3 s, drops a reading 0.3 s to 0.7 s from its id and confuses it only past 0.7 s; it "
      "holds the worst condition when the confusion margin (0.7 s - |bias|) / std95 is at "
      "least 6 (the miss margin (0.3 s - |bias|) / std95 says how often a marker would be dropped):\n\n"
      "| ids | spacing s in t | max_t_error [1e-3] | confusion margin [std95] | miss margin [std95] | holds 6 sigma | "
      "conditions holding 6 sigma | conditions with miss margin < 3 |\n"
      "|---|---|---|---|---|---|---|---|\n";
  int largest = 0;
  std::string failing;  // per book, the judged conditions below a 6-sigma confusion margin
  for (int n : {5, 17, 33}) {
    if (n > static_cast<int>(book_size)) break;
    if (CodeBookCapacityRow(n, ws, t, &md, &failing)) largest = n;
  }
  if (!failing.empty()) md += "\n" + failing;
  md += "\nLargest nested code book with zero confusions in these frames and a 6-sigma margin in the "
        "worst condition: **" + (largest ? std::to_string(largest) + " ids" : std::string("none")) +
        "**" + (wrong ? " (but " + std::to_string(wrong) + " wrong ids were seen)" : std::string()) + ".\n\n";
  return md;
}

}  // namespace

std::string RingCodeBookMarkdown(const std::vector<FrameRow>& rows) {
  const std::vector<double>& book = RingCodeBookT();
  // Ring rows of a sweep that shows more than one id: one section per ring-family detector.
  std::map<std::string, RingCodeBookRows> by_detector;
  for (const FrameRow& r : rows) {
    if (r.family != "ring" || r.marker < 0 || r.id < 0 || r.id >= static_cast<int>(book.size())) continue;
    by_detector[r.detector].frames.push_back(&r);
    by_detector[r.detector].ids.insert(r.id);
  }
  std::string md;
  for (const auto& [detector, detector_rows] : by_detector) {
    if (detector_rows.ids.size() < 2) continue;
    if (md.empty()) {
      md = "## Ring code book\n\n"
           "The decoded t is the one the detection's own keypoints give (frames.csv `ring_t`, "
           "t = RingTForCrossRatio(R(A, E, F, C))); its error is decoded minus printed t. A reading "
           "more than the detector's `max_t_error` from every id is dropped by its id check, so "
           "these errors are those of detected markers; the misses are counted beside them.\n\n";
    }
    md += "### " + detector + "\n\n";
    int wrong = 0;
    md += IdConfusionMarkdown(detector_rows, book, &wrong);
    const TErrors t = CollectTErrors(detector_rows, book);
    md += TErrorTablesMarkdown(t, book);
    int unjudged = 0;
    const TErrorCell* worst = WorstCondition(t, &unjudged);
    if (worst) md += CapacityMarkdown(t, *worst, unjudged, wrong, book.size());
  }
  return md;
}

std::string BootstrapTableMarkdown(const std::vector<FrameRow>& rows, const std::string& axis) {
  // detector -> axis value -> translation errors of the posed rows.
  std::map<std::string, std::map<double, std::vector<double>>> errors;
  std::set<double> values;
  for (const FrameRow& r : rows) {
    const double x = AxisValue(r, axis);
    if (r.marker < 0 || !std::isfinite(x)) continue;
    values.insert(x);
    auto& cell = errors[r.detector][x];
    if (r.has_pose && std::isfinite(r.error.translation_norm_mm)) cell.push_back(r.error.translation_norm_mm);
  }
  if (values.empty()) return "";
  std::string md = "## Translation error by " + axis + " (mean, 95 % bootstrap interval, n)\n\n";
  md += "Percentile bootstrap of the mean over the posed frames of each cell (" +
        std::to_string(kBootstrapResamples) + " resamples, seed " + std::to_string(kBootstrapSeed) +
        "); mm.\n\n| detector |";
  std::string rule = "|---|";
  for (const double x : values) {
    md += " " + axis + " = " + Fmt(x, 4) + " |";
    rule += "---|";
  }
  md += "\n" + rule + "\n";
  for (const auto& [detector, cells] : errors) {
    md += "| " + detector + " |";
    for (const double x : values) {
      const auto it = cells.find(x);
      const std::vector<double> e = it == cells.end() ? std::vector<double>() : it->second;
      if (e.empty()) {
        md += " - |";
        continue;
      }
      const BootstrapInterval ci = BootstrapMeanInterval(e, kBootstrapResamples, kBootstrapSeed);
      md += " " + Fmt(ci.mean) + (e.size() > 1 ? " [" + Fmt(ci.lo) + ", " + Fmt(ci.hi) + "]" : "") + " (" +
            std::to_string(e.size()) + ") |";
    }
    md += "\n";
  }
  return md + "\n";
}

BootstrapInterval BootstrapMeanInterval(const std::vector<double>& values, int resamples, uint64_t seed) {
  BootstrapInterval out;
  if (values.empty()) return out;
  double sum = 0;
  for (const double v : values) sum += v;
  out.mean = sum / values.size();
  Rng rng(seed);
  std::vector<double> means;
  means.reserve(static_cast<size_t>(resamples));
  const int n = static_cast<int>(values.size());
  for (int b = 0; b < resamples; ++b) {
    double s = 0;
    for (int i = 0; i < n; ++i) s += values[static_cast<size_t>(rng.UniformInt(0, n - 1))];
    means.push_back(s / n);
  }
  std::sort(means.begin(), means.end());
  // Percentiles by the nearest rank.
  const auto rank = [&](double q) {
    return means[static_cast<size_t>(std::clamp(std::ceil(q * resamples) - 1, 0.0, resamples - 1.0))];
  };
  out.lo = rank(0.025);
  out.hi = rank(0.975);
  return out;
}

std::string RenderConditionsSentence(const std::string& experiment_file, const std::string& lab_json) {
  if (experiment_file.empty()) {
    return "Render conditions: not known here (a dataset given to ringsim validate; its labels record them).";
  }
  const ConfigNode experiment = ConfigNode::LoadFile(experiment_file);
  const std::string scene_file = ResolvePath(experiment_file, experiment.String("scene"));
  const ConfigNode scene = ConfigNode::LoadFile(scene_file);
  std::vector<std::string> physics;
  for (const char* key : {"light", "optics", "sensor", "exposure_us", "motion"}) {
    if (scene.Has(key)) physics.push_back(key);
  }
  const bool lab = scene.Has("gltf") || scene.Has("arm") || experiment.Has("arm");
  const bool arm_noise = experiment.Has("arm_repeatability") || experiment.Has("arm");
  std::string s = "Render conditions: ";
  if (physics.empty()) {
    s += "an **ideal camera** (pinhole with exact lens distortion, supersampled pixels, paper and ink "
         "mapped linearly to grey levels). Not simulated: lens blur, diffraction, vignetting, sensor "
         "noise, exposure, motion blur, lighting";
    // The lab's sources below add some of these (vignetting, illumination) to the image.
    if (!lab_json.empty()) s += " by the camera itself";
  } else {
    std::string list;
    for (const auto& k : physics) list += (list.empty() ? "" : ", ") + k;
    s += "a **physical camera** (scene sections: " + list + "): ";
    s += scene.Has("optics") ? "lens PSF, defocus and vignetting are simulated" : "no lens model (ideal optics)";
    s += scene.Has("sensor") ? "; the EMVA 1288 sensor adds shot, read and fixed-pattern noise and quantises"
                             : "; no sensor noise";
    s += scene.Has("motion") ? "; motion blur is simulated" : "; no motion blur";
    s += ". Not simulated: aberrations beyond the PSF model, colour, rolling-shutter wobble unless "
         "configured, specular reflections";
  }
  s += lab ? "; the scene is the **lab** (meshes and/or the UR5e arm, which can occlude the marker)"
           : "; markers float in front of a uniform background";
  s += arm_noise ? "; the true pose scatters around the arm's commanded pose (repeatability)" : "";
  if (!lab_json.empty()) {
    // The lab's error sources (scene/lab.h, docs/lab.md), from the sweep's lab.json.
    const nlohmann::json lab = LoadJsonFile(lab_json);
    const nlohmann::json& conditions = lab["conditions"];
    const bool budget = conditions.size() > 1;
    std::string sources;
    for (const auto& condition : conditions) {
      if (budget && condition.value("name", std::string()) != "lab") continue;
      for (const auto& source : condition["lab"].items()) sources += (sources.empty() ? "" : ", ") + source.key();
    }
    s += "; the lab's error sources are on (" + (sources.empty() ? std::string("none") : sources) + "; docs/lab.md)" +
         (budget ? ", each alone and all but each (error budget)" : "");
  }
  return s + ". (Experiment " + experiment_file + ", scene " + scene_file + ".)";
}

namespace {

// A family's name as a reader knows the marker.
std::string MarkerName(const std::string& family) {
  if (family == "ring") return "circular ring";
  if (family == "apriltag") return "AprilTag";
  if (family == "aruco") return "ArUco";
  if (family == "checkerboard") return "checkerboard";
  return family.empty() ? std::string("user") : family;
}

std::string Percent(double rate) { return std::isfinite(rate) ? Fmt(100 * rate) + " %" : std::string("-"); }

std::string IntervalText(const DetectorRanking& r) {
  if (!std::isfinite(r.lo_mm)) return "";
  return Fmt(r.lo_mm) + "–" + Fmt(r.hi_mm);
}

}  // namespace

std::vector<DetectorRanking> RankDetectors(const Summary& summary, const std::vector<FrameRow>& rows) {
  std::map<std::string, std::vector<double>> errors;  // detector -> posed rows' translation errors
  for (const FrameRow& r : rows) {
    if (r.marker >= 0 && r.has_pose && std::isfinite(r.error.translation_norm_mm)) {
      errors[r.detector].push_back(r.error.translation_norm_mm);
    }
  }
  std::vector<DetectorRanking> out;
  double best_rate = 0;
  for (const auto& [name, d] : summary.detectors) {
    DetectorRanking r;
    r.detector = name;
    r.family = d.family;
    r.detection_rate = d.overall.detection_rate;
    const auto it = errors.find(name);
    if (it != errors.end()) {
      const BootstrapInterval ci = BootstrapMeanInterval(it->second, kBootstrapResamples, kBootstrapSeed);
      r.posed = static_cast<int>(it->second.size());
      r.mean_mm = ci.mean;
      if (r.posed > 1) r.lo_mm = ci.lo, r.hi_mm = ci.hi;
    } else if (rows.empty() && d.overall.translation_mm.n > 0) {
      r.posed = d.overall.translation_mm.n;
      r.mean_mm = d.overall.translation_mm.mean;
    }
    if (std::isfinite(r.detection_rate)) best_rate = std::max(best_rate, r.detection_rate);
    out.push_back(r);
  }
  for (DetectorRanking& r : out) {
    r.ranked_by_error = r.posed > 0 && std::isfinite(r.mean_mm) && std::isfinite(r.detection_rate) &&
                        r.detection_rate >= kRankMinRateFraction * best_rate;
  }
  std::stable_sort(out.begin(), out.end(), [](const DetectorRanking& a, const DetectorRanking& b) {
    if (a.ranked_by_error != b.ranked_by_error) return a.ranked_by_error;
    if (a.ranked_by_error) {
      if (a.mean_mm != b.mean_mm) return a.mean_mm < b.mean_mm;
    } else {
      const double ra = std::isfinite(a.detection_rate) ? a.detection_rate : -1;
      const double rb = std::isfinite(b.detection_rate) ? b.detection_rate : -1;
      if (ra != rb) return ra > rb;
    }
    return a.detector < b.detector;
  });
  return out;
}

std::string ReportHeadline(const Summary& summary, const std::vector<FrameRow>& rows) {
  const std::vector<DetectorRanking> ranking = RankDetectors(summary, rows);
  if (ranking.empty()) return "**Answer:** no detector ran on this sweep.";
  if (!ranking.front().ranked_by_error) {
    std::string rates;
    for (const DetectorRanking& r : ranking) rates += (rates.empty() ? "" : ", ") + r.detector + " " + Percent(r.detection_rate);
    return "**Answer:** no detector posed a marker on this sweep (detection rate: " + rates + ").";
  }
  const DetectorRanking& best = ranking.front();
  const std::string interval = IntervalText(best);
  std::string s = "**Answer:** ";
  s += ranking.size() == 1 ? "the " + MarkerName(best.family) + " marker with detector **" + best.detector +
                                 "**, the only detector of this sweep, "
                           : "the **" + MarkerName(best.family) + "** marker with detector **" + best.detector +
                                 "** did best on this sweep: it ";
  s += "measured the marker's position to a mean translation error of **" + Fmt(best.mean_mm) + " mm** (" +
       (interval.empty() ? std::string() : "95 % interval " + interval + " mm, ") + std::to_string(best.posed) +
       " posed frames) and detected " + Percent(best.detection_rate) + " of its markers";
  if (ranking.size() > 1 && ranking[1].ranked_by_error) {
    const DetectorRanking& next = ranking[1];
    const std::string next_interval = IntervalText(next);
    std::string marker = MarkerName(next.family);
    std::transform(marker.begin(), marker.end(), marker.begin(), [](unsigned char c) { return std::tolower(c); });
    s += "; the next, " + next.detector + (marker == next.detector ? "" : " (" + MarkerName(next.family) + ")") +
         ", had " + Fmt(next.mean_mm) + " mm" +
         (next_interval.empty() ? std::string() : " (" + next_interval + ")");
    if (best.mean_mm > 0) s += ", " + Fmt(next.mean_mm / best.mean_mm, 2) + " times as much";
    s += ".";
    if (std::isfinite(best.hi_mm) && std::isfinite(next.lo_mm)) {
      s += best.hi_mm < next.lo_mm ? " The two 95 % intervals do not overlap."
                                   : " The two 95 % intervals overlap, so this sweep does not tell them apart.";
    }
  } else {
    s += ".";
  }
  std::string after;  // detectors ranked after for their detection rate
  for (const DetectorRanking& r : ranking) {
    if (!r.ranked_by_error) after += (after.empty() ? "" : ", ") + r.detector + " (" + Percent(r.detection_rate) + ")";
  }
  if (!after.empty() && ranking.size() > 1) {
    s += " Ranked last for detecting less than " + Fmt(100 * kRankMinRateFraction) + " % as often as the best: " +
         after + ".";
  }
  return s;
}

namespace {

// The summary table in the headline's ranking, its columns grouped (accuracy, detection, time).
std::string RankedTableMarkdown(const Summary& summary, const std::vector<DetectorRanking>& ranking) {
  std::string md = "## Summary, best first\n\n";
  md += "Detectors in the headline's order (mean translation error over the posed frames among those that "
        "detect at least " + Fmt(100 * kRankMinRateFraction) + " % as often as the best, then by detection rate). "
        "Columns: accuracy (t = translation, r = rotation error), detection, time.\n\n";
  md += "<!-- column groups: 2, accuracy 9, detection 4, time 1 -->\n";
  md += "| rank | detector | t err mean [mm] | 95 % interval | t err median | t err p95 | r err mean [deg] | "
        "r err p95 | t bias x/y/z [mm] | t std x/y/z [mm] | keypoint [px] | detection rate | wrong ids | "
        "false pos. | flips | time [ms] |\n";
  md += "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  std::string over_budget;  // detectors that used up their time budget on some frame
  int rank = 0;
  for (const DetectorRanking& r : ranking) {
    const std::string& name = r.detector;
    const DetectorSummary& d = summary.detectors.at(name);
    const SummaryBucket& o = d.overall;
    auto vec = [](const Eigen::Vector3d& v) { return Fmt(v.x(), 2) + " / " + Fmt(v.y(), 2) + " / " + Fmt(v.z(), 2); };
    const std::string interval = IntervalText(r);
    md += "| " + std::to_string(++rank) + " | " + name + " | " + Fmt(o.translation_mm.mean) + " | " +
          (interval.empty() ? "-" : interval) + " | " + Fmt(o.translation_mm.median) + " | " +
          Fmt(o.translation_mm.p95) + " | " + Fmt(o.rotation_deg.mean) + " | " + Fmt(o.rotation_deg.p95) + " | " +
          vec(o.translation_axes_mm.bias) + " | " + vec(o.translation_axes_mm.std) + " | " + Fmt(o.keypoint_px.mean) +
          " | " + Fmt(o.detection_rate) + " | " + std::to_string(o.wrong_ids) + " | " +
          std::to_string(o.false_positives) + " | " + std::to_string(o.flips) + " | " + Fmt(o.time_ms.mean) + " |\n";
    if (o.over_budget.value_or(0) > 0) {
      over_budget += (over_budget.empty() ? "" : ", ") + name + " on " + std::to_string(*o.over_budget) + " of " +
                     std::to_string(o.frames) + " frames";
    }
  }
  md += "\n";
  if (!over_budget.empty()) {
    md += "Over its time budget (the search stopped early, frames.csv `over_budget`): " + over_budget + ".\n\n";
  }
  return md;
}

// Per sweep point, per detector: the point's figures.
std::string PerPointMarkdown(const Summary& summary) {
  std::string md;
  md += "## Per sweep point\n\n";
  for (const auto& [name, d] : summary.detectors) {
    md += "### " + name + "\n\n";
    md += "| point | group | values | rate | t err mean [mm] | t err max | rel. err [%] | r err mean [deg] | Δt eq.17 [mm] | Δr eq.17 [deg] | rel. Δt mean [mm] | arm t [mm] |\n";
    md += "|---|---|---|---|---|---|---|---|---|---|---|---|\n";
    for (const SummaryPoint& point : d.points) {
      const SummaryBucket& p = point.stats;
      std::string values;
      for (const auto& [k, v] : SweptAxes(point.values)) values += (values.empty() ? "" : " ") + k + "=" + Fmt(v, 4);
      md += "| " + std::to_string(point.values.point) + " | " + point.group + " | " + values + " | " +
            Fmt(p.detection_rate) + " | " + Fmt(p.translation_mm.mean) + " | " + Fmt(p.translation_mm.max) + " | " +
            Fmt(p.relative_error_pct.mean) + " | " + Fmt(p.rotation_deg.mean) + " | " +
            Fmt(p.relative.eq17_translation_mm) + " | " + Fmt(p.relative.eq17_rotation_deg) + " | " +
            Fmt(p.relative.translation_mm.mean) + " | " + Fmt(p.arm.translation_mm.mean) + " |\n";
    }
    md += "\n";
  }
  return md;
}

}  // namespace

std::string ReportMarkdown(const Summary& summary, const ExperimentPaperTables& paper,
                           const std::vector<ReportPlot>& plots,
                           const std::vector<FrameRow>& rows, const SweepConditions* conditions) {
  std::string md = "# ringsim report: " + summary.experiment + "\n\n";
  // The answer first: the headline, the main plot, the ranked table.
  md += ReportHeadline(summary, rows) + "\n\n";
  const ReportPlot* main_plot = nullptr;
  for (const ReportPlot& p : plots) {
    if (p.main && !main_plot) main_plot = &p;
  }
  if (main_plot) md += "![" + main_plot->caption + "](" + main_plot->path + ")\n\n";
  md += RankedTableMarkdown(summary, RankDetectors(summary, rows));
  md += "## About this run\n\n";
  md += "Frames: " + std::to_string(summary.frames) + " of " + std::to_string(summary.planned_frames) +
        " planned; seed " + std::to_string(summary.seed) + ". Errors are estimate minus truth in the "
        "camera frame (x right, y down, z forward); rotation errors are the rotation vector of "
        "R_est R_true^T.\n\n";
  md += PaperTablesMarkdown(summary, paper, conditions);
  md += PerPointMarkdown(summary);
  if (plots.size() > (main_plot ? 1u : 0u)) {
    md += "## Plots\n\n";
    for (const ReportPlot& p : plots) {
      if (&p != main_plot) md += "![" + p.caption + "](" + p.path + ")\n\n";
    }
  }
  md += RingShapesMarkdown(summary);
  return md;
}

namespace {

// Whether every series has the same y at every x (their lines would lie on each other).
bool SeriesCoincide(const std::vector<PlotSeries>& series) {
  for (size_t k = 1; k < series.size(); ++k) {
    if (series[k].x != series[0].x || series[k].y.size() != series[0].y.size()) return false;
    for (size_t i = 0; i < series[k].y.size(); ++i) {
      const double a = series[0].y[i], b = series[k].y[i];
      if (!(a == b) && !(std::isnan(a) && std::isnan(b))) return false;
    }
  }
  return series.size() > 1;
}

// One series per detector: the mean translation error of the posed rows at each value of
// `axis`, with its 95 % percentile-bootstrap interval (BootstrapTableMarkdown's figures).
std::vector<PlotSeries> ErrorSeriesWithIntervals(const std::vector<FrameRow>& rows, const std::string& axis,
                                                 const std::vector<DetectorRanking>& ranking) {
  std::map<std::string, std::map<double, std::vector<double>>> errors;
  for (const FrameRow& r : rows) {
    const double x = AxisValue(r, axis);
    if (r.marker < 0 || !std::isfinite(x)) continue;
    auto& cell = errors[r.detector][x];
    if (r.has_pose && std::isfinite(r.error.translation_norm_mm)) cell.push_back(r.error.translation_norm_mm);
  }
  std::vector<PlotSeries> out;
  for (const DetectorRanking& d : ranking) {  // legend in the ranking's order
    PlotSeries s;
    s.name = d.detector;
    for (const auto& [x, e] : errors[d.detector]) {
      const BootstrapInterval ci = BootstrapMeanInterval(e, kBootstrapResamples, kBootstrapSeed);
      s.x.push_back(x);
      s.y.push_back(ci.mean);
      s.y_lo.push_back(e.size() > 1 ? ci.lo : NAN);
      s.y_hi.push_back(e.size() > 1 ? ci.hi : NAN);
    }
    out.push_back(s);
  }
  return out;
}

// The marker sizes, cameras and true distances the sweep covered (the paper-table check).
SweepConditions ConditionsOf(const Experiment& e, const std::vector<FrameRow>& rows) {
  SweepConditions c;
  std::set<double> sizes;
  for (const ExperimentMarker& m : e.markers) sizes.insert(m.spec.size_m * 1e3);
  for (const SweepAxis& axis : e.axes) {
    if (axis.name == "size_mm") sizes = std::set<double>(axis.values.begin(), axis.values.end());
  }
  c.sizes_mm.assign(sizes.begin(), sizes.end());
  std::set<std::pair<int, int>> cameras;
  if (e.camera_values.empty()) cameras.insert({e.base_scene.camera.width, e.base_scene.camera.height});
  for (const CameraIntrinsics& camera : e.camera_values) cameras.insert({camera.width, camera.height});
  c.cameras.assign(cameras.begin(), cameras.end());
  for (const FrameRow& r : rows) {
    if (r.marker < 0) continue;
    const double d = r.truth.translation.norm();
    if (!std::isfinite(d)) continue;
    c.distance_lo_m = std::isfinite(c.distance_lo_m) ? std::min(c.distance_lo_m, d) : d;
    c.distance_hi_m = std::isfinite(c.distance_hi_m) ? std::max(c.distance_hi_m, d) : d;
  }
  return c;
}

}  // namespace

void WriteReport(const std::string& out_dir, const Summary& summary, const std::string& experiment_file) {
  if (experiment_file.empty()) return WriteReport(out_dir, summary, nullptr);
  const Experiment experiment = LoadExperiment(experiment_file);
  WriteReport(out_dir, summary, &experiment);
}

namespace {

// The report's plots as they are written: files under plots/, their captions, the SVG text
// that report.html inlines, and the sentences for plots left out (coinciding lines).
struct ReportPlots {
  std::string out_dir;
  std::vector<ReportPlot> plots;
  std::map<std::string, std::string> svgs;  // plot path -> SVG
  std::string not_drawn;

  void Add(const std::string& file, const std::string& svg, const std::string& caption, bool main) {
    WriteFileAtomic(out_dir + "/plots/" + file, svg);
    plots.push_back({"plots/" + file, caption, main});
    svgs["plots/" + file] = svg;
  }
};

// A plot of one point figure against a sweep axis, one line per detector.
struct LinePlotSpec {
  std::string file, axis, x_label, title, y_label, caption;
};

// Draws `spec`, or, when every detector's line lies on the others', says what they share.
void AddLinePlot(const Summary& summary, const LinePlotSpec& spec, const PointFigure& y, ReportPlots* out) {
  PlotOptions o;
  o.title = spec.title;
  o.x_label = spec.x_label;
  o.y_label = spec.y_label;
  // Errors can span decades (a detector near its range limit); rates cannot.
  if (spec.y_label.find("error") != std::string::npos) o.log_y_min_decades = 2;
  const std::vector<PlotSeries> series = SeriesAlong(summary.detectors, spec.axis, y);
  if (SeriesCoincide(series)) {
    // Lines on top of each other hide all but one: say what they share instead.
    std::string values;
    for (size_t i = 0; i < series[0].x.size(); ++i) {
      values += (values.empty() ? "" : ", ") + Fmt(series[0].x[i], 4) + ": " + Fmt(series[0].y[i]);
    }
    out->not_drawn += spec.title + " is not drawn: every detector has the same " + spec.y_label + " at every " +
                      spec.x_label + " (" + values + ").\n\n";
    return;
  }
  out->Add(spec.file, LinePlotSvg(series, o), spec.caption, false);
}

// The main plot: mean translation error against the swept axis, with 95 % intervals from
// frames.csv (without it, the summary's point means).
void AddMainPlot(const Summary& summary, const std::vector<FrameRow>& rows, const std::vector<DetectorRanking>& ranking,
                 const std::string& axis, ReportPlots* out) {
  if (axis.empty()) return;
  PlotOptions o;
  o.title = "Translation error vs " + axis;
  o.x_label = axis == "distance_m" ? "distance [m]" : axis;
  o.y_label = "mean translation error [mm]";
  o.log_y_min_decades = 2;
  const std::string file = axis == "distance_m" ? "error_vs_distance.svg" : "error_vs_" + axis + ".svg";
  if (!rows.empty()) {
    out->Add(file, LinePlotSvg(ErrorSeriesWithIntervals(rows, axis, ranking), o),
             "Mean translation error (norm of estimate minus truth) of each detector against " + axis +
                 ", over the posed frames at each value (the other swept values pooled); bars: 95 % "
                 "percentile-bootstrap interval of the mean. Colour and shape follow the marker family.",
             true);
    return;
  }
  out->Add(file,
           LinePlotSvg(SeriesAlong(summary.detectors, axis, [](const SummaryBucket& p) { return p.translation_mm.mean; }),
                       o),
           "Mean translation error of each detector against " + axis +
               " (the summary's point means; without frames.csv there are no intervals).",
           true);
}

// Recognition against distance and exposure, rotation error against angle, and the relative
// protocols' (5.5-5.7) deviation of each move from its group's first pose.
void AddSweepPlots(const Summary& summary, ReportPlots* out) {
  const auto rate = [](const SummaryBucket& p) { return p.detection_rate; };
  if (VaryingAxis(summary, {"distance_m"}) == "distance_m") {
    AddLinePlot(summary, {"recognition_vs_distance.svg", "distance_m", "distance [m]", "Recognition rate vs distance",
                          "detection rate",
                          "Fraction of the markers each detector found with the right id, against distance (the other "
                          "swept values pooled)."},
                rate, out);
  }
  const std::string angle = VaryingAxis(summary, {"yaw_deg", "pitch_deg", "roll_deg"});
  if (!angle.empty()) {
    AddLinePlot(summary, {"error_vs_angle.svg", angle, angle, "Rotation error vs angle", "mean rotation error [deg]",
                          "Mean rotation error (the angle of R_est R_true^T) of each detector against " + angle +
                              ", the other swept values pooled."},
                [](const SummaryBucket& p) { return p.rotation_deg.mean; }, out);
  }
  bool has_relative = false;
  for (const auto& [name, d] : summary.detectors) has_relative |= d.overall.relative.n > 0;
  const std::string moved = VaryingAxis(summary, {"offset_x_mm", "offset_y_mm", "yaw_deg", "pitch_deg", "roll_deg", "distance_m"});
  if (has_relative && !moved.empty()) {
    AddLinePlot(summary, {"relative_error_vs_" + moved + ".svg", moved, moved,
                          "Relative translation error (against the group's first pose)",
                          "mean relative translation error [mm]",
                          "Mean deviation of each move's measured translation from the true move, relative to its "
                          "group's first pose, against " + moved + " (the paper's relative protocol)."},
                [](const SummaryBucket& p) { return p.relative.translation_mm.mean; }, out);
  }
  if (VaryingAxis(summary, {"exposure_us"}) == "exposure_us") {
    AddLinePlot(summary, {"recognition_vs_exposure.svg", "exposure_us", "exposure [us]", "Recognition rate vs exposure",
                          "detection rate",
                          "Fraction of the markers each detector found with the right id, against exposure time."},
                rate, out);
  }
}

// Fig. 6: h per ring against exposure (one series per ring-family detector and ring).
void AddRingRatioPlot(const Summary& summary, ReportPlots* out) {
  std::vector<PlotSeries> series;
  for (const auto& [name, d] : summary.detectors) {
    if (!d.overall.ring_shapes) continue;
    for (size_t ring = 0; ring < 5; ++ring) {
      const std::map<std::string, DetectorSummary> one = {{name + " " + static_cast<char>('A' + ring), d}};
      auto s = SeriesAlong(one, "exposure_us", [ring](const SummaryBucket& p) {
        return p.ring_shapes ? p.ring_shapes->rings[ring].h.mean : NAN;
      });
      series.insert(series.end(), s.begin(), s.end());
    }
  }
  PlotOptions o;
  o.title = "Ring ratio h vs exposure (paper Fig. 6)";
  o.x_label = "exposure [us]";
  o.y_label = "h (outer / inner semi-major axis)";
  o.y_from_zero = false;
  out->Add("h_vs_exposure.svg", LinePlotSvg(series, o),
           "Mean ratio h of each ring's outer to inner ellipse semi-major axis (rings A-E) against exposure; "
           "the printed ratio is 2 and the paper accepts 1.55-2 (its Fig. 6).",
           false);
}

// Fig. 7: delta-phi against u/v (bins of 0.1), one series per detector.
void AddInclinationPlot(const Summary& summary, ReportPlots* out) {
  std::vector<PlotSeries> series;
  for (const auto& [name, d] : summary.detectors) {
    if (!d.overall.ring_shapes) continue;
    PlotSeries s;
    s.name = name;
    for (const DeltaPhiBin& b : d.overall.ring_shapes->delta_phi_by_u_over_v) {
      s.x.push_back(0.5 * (b.u_over_v_from + b.u_over_v_to));
      s.y.push_back(b.delta_phi_mean_deg);
    }
    series.push_back(s);
  }
  PlotOptions o;
  o.title = "Inclination difference delta-phi vs u/v (paper Fig. 7)";
  o.x_label = "u/v (outer ellipse semi-major / semi-minor axis)";
  o.y_label = "mean delta-phi [deg]";
  out->Add("delta_phi_vs_u_over_v.svg", LinePlotSvg(series, o),
           "Mean difference of the inner and outer ellipses' inclinations against the outer ellipse's axis ratio "
           "u/v, in bins of 0.1 (the paper's Fig. 7: above u/v = 1.2 it stays below 3 deg).",
           false);
}

// Under "About this run": the overrides, the experiment's own description, the render
// conditions.
std::string AboutMarkdown(const Summary& summary, const Experiment* experiment, const std::string& out_dir) {
  const std::string experiment_file = experiment ? experiment->file : "";
  std::string about;
  if (!summary.overrides.empty()) {
    // A run that is not the file as written says so before the file's own description (whose
    // frame counts the overrides may contradict).
    std::string list;
    for (const std::string& o : summary.overrides) list += (list.empty() ? "`" : ", `") + o + "`";
    about += "**Not the experiment file as written:** run with " + list +
             " (`ringsim sweep` overrides); where the description below disagrees, these count.\n\n";
  }
  if (experiment && !experiment->description.empty()) {
    about += experiment->description + " (" + experiment_file + ")\n\n";
  }
  // A user's detector says where its detections came from.
  for (const auto& [label, d] : summary.detectors) {
    if (!d.source.empty()) about += "Detections of `" + label + "`: " + d.source + ".\n\n";
  }
  const std::string lab_json = FileExists(out_dir + "/lab.json") ? out_dir + "/lab.json" : "";
  return about + RenderConditionsSentence(experiment_file, lab_json) + "\n\n";
}

// The sections WriteReport adds to ReportMarkdown's text: the plots' notes, the error budget,
// what is known about the run, the code-book study and the error table.
void InsertSections(const Summary& summary, const std::vector<FrameRow>& rows, const std::string& axis,
                    const std::string& not_drawn, const std::string& about, std::string* md) {
  if (!not_drawn.empty()) {
    const size_t at = md->find("## Plots\n");
    md->insert(at == std::string::npos ? md->find("## Per sweep point\n") : at + 10, not_drawn);
  }
  if (summary.error_budget) {
    const size_t at = md->find("## Per sweep point\n");
    md->insert(at == std::string::npos ? md->size() : at, ErrorBudgetReportMarkdown(*summary.error_budget));
  }
  const std::string kAbout = "## About this run\n\n";
  const size_t about_at = md->find(kAbout);
  md->insert(about_at == std::string::npos ? md->size() : about_at + kAbout.size(), about);
  const size_t per_point = md->find("## Per sweep point\n");
  if (!rows.empty() && per_point != std::string::npos) {
    // The code-book study's section (sweeps that show several ring ids), then the error table.
    std::string inserted = RingCodeBookMarkdown(rows);
    if (!axis.empty()) inserted += BootstrapTableMarkdown(rows, axis);
    md->insert(per_point, inserted);
  }
}

}  // namespace

void WriteReport(const std::string& out_dir, const Summary& summary, const Experiment* experiment) {
  const std::string frames_csv = out_dir + "/frames.csv";
  const std::vector<FrameRow> rows = FileExists(frames_csv) ? ReadFramesCsv(frames_csv) : std::vector<FrameRow>();
  const std::vector<DetectorRanking> ranking = RankDetectors(summary, rows);
  EnsureWritableDirectory(out_dir + "/plots");
  ReportPlots report_plots{out_dir, {}, {}, {}};
  auto add_svg = [&](const std::string& file, const std::string& svg, const std::string& caption, bool main) {
    report_plots.Add(file, svg, caption, main);
  };
  const std::string axis = VaryingAxis(summary, {"distance_m", "yaw_deg", "pitch_deg", "roll_deg", "exposure_us",
                                                 "size_mm", "offset_x_mm", "offset_y_mm", "width_px"});
  AddMainPlot(summary, rows, ranking, axis, &report_plots);
  AddSweepPlots(summary, &report_plots);
  if (HasRingShapes(summary)) {
    if (VaryingAxis(summary, {"exposure_us"}) == "exposure_us") AddRingRatioPlot(summary, &report_plots);
    AddInclinationPlot(summary, &report_plots);
  }
  if (summary.error_budget) {
    // Without a swept axis an error-budget sweep's answer is its budget: the first budget
    // plot is then the main plot, under the headline.
    for (const ErrorBudgetPlot& p : ErrorBudgetPlots(*summary.error_budget)) add_svg(p.file, p.svg, p.caption, axis.empty());
  }
  const ExperimentPaperTables no_tables;
  const ExperimentPaperTables& paper = experiment ? experiment->paper_tables : no_tables;
  std::unique_ptr<SweepConditions> conditions;
  if (experiment && !paper.numbers.empty()) {
    conditions = std::make_unique<SweepConditions>(ConditionsOf(*experiment, rows));
  }
  std::string md = ReportMarkdown(summary, paper, report_plots.plots, rows, conditions.get());
  InsertSections(summary, rows, axis, report_plots.not_drawn, AboutMarkdown(summary, experiment, out_dir), &md);
  WriteFileAtomic(out_dir + "/report.md", md);
  WriteFileAtomic(out_dir + "/report.html", MarkdownToHtml(md, report_plots.svgs));
}

}  // namespace ringsim
