#include "validate/gate.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "core/config.h"
#include "core/error.h"

namespace ringsim {
namespace {

std::string Num(double v) {
  if (std::isnan(v)) return "none";
  char buf[64];
  std::snprintf(buf, sizeof(buf), "%.6g", v);
  return buf;
}

// The value of a Stats field, NaN when the stats hold no value.
double StatOf(const Stats& s, const std::string& which) {
  if (s.n == 0) return NAN;
  if (which == "mean") return s.mean;
  if (which == "median") return s.median;
  return s.p95;
}

// The metric of one bucket (a point or the overall figures).
double MetricOf(const SummaryBucket& b, const std::string& metric) {
  if (metric == "translation_mean_mm") return StatOf(b.translation_mm, "mean");
  if (metric == "translation_median_mm") return StatOf(b.translation_mm, "median");
  if (metric == "translation_p95_mm") return StatOf(b.translation_mm, "p95");
  if (metric == "rotation_mean_deg") return StatOf(b.rotation_deg, "mean");
  if (metric == "rotation_median_deg") return StatOf(b.rotation_deg, "median");
  if (metric == "rotation_p95_deg") return StatOf(b.rotation_deg, "p95");
  if (metric == "keypoint_mean_px") return StatOf(b.keypoint_px, "mean");
  if (metric == "keypoint_p95_px") return StatOf(b.keypoint_px, "p95");
  if (metric == "detection_rate") return b.truths > 0 ? static_cast<double>(b.detected) / b.truths : NAN;
  if (metric == "flip_rate") return b.flip_rate;
  if (metric == "false_positives") return b.false_positives;
  if (metric == "wrong_ids") return b.wrong_ids;
  if (metric == "time_median_ms") return StatOf(b.time_ms, "median");
  RINGSIM_CHECK(false);
  return NAN;
}

std::string XmlEscape(const std::string& s) {
  std::string out;
  for (char c : s) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      case '\'': out += "&apos;"; break;
      default:
        // XML 1.0 allows no control characters but tab, newline and carriage return.
        if (static_cast<unsigned char>(c) < 0x20 && c != '\t' && c != '\n' && c != '\r') {
          out += '?';
        } else {
          out += c;
        }
    }
  }
  return out;
}

std::string BoundText(const Floor& f) {
  std::string s;
  if (f.min) s += ">= " + Num(*f.min);
  if (f.max) s += (s.empty() ? "" : " and ") + std::string("<= ") + Num(*f.max);
  return s;
}

}  // namespace

const std::vector<std::string>& GateMetrics() {
  static const std::vector<std::string> kMetrics = {
      "translation_mean_mm", "translation_median_mm", "translation_p95_mm", "rotation_mean_deg",
      "rotation_median_deg", "rotation_p95_deg",      "keypoint_mean_px",   "keypoint_p95_px",
      "detection_rate",      "flip_rate",             "false_positives",    "wrong_ids",
      "time_median_ms"};
  return kMetrics;
}

GateFile LoadGateFile(const std::string& path) {
  static const std::vector<std::string> kAxes = {"distance_m",  "yaw_deg",     "pitch_deg", "roll_deg",
                                                 "exposure_us", "size_mm",     "offset_x_mm",
                                                 "offset_y_mm", "width_px",    "height_px"};
  const ConfigNode root = ConfigNode::LoadFile(path);
  if (!root.IsMap()) throw Error(path, "", "expected a map with `floors:`");
  root.CheckKeys({"experiment", "floors"});
  GateFile file;
  if (root.Has("experiment")) file.experiment = root.String("experiment");
  const ConfigNode list = root.Child("floors");
  if (!list.IsSequence()) throw list.MakeError("", "expected a list of floors");
  for (const ConfigNode& f : list.Elements()) {
    if (!f.IsMap()) throw f.MakeError("", "expected {detector, metric, ..., max | min}");
    f.CheckKeys({"detector", "metric", "distance_m", "at", "from_m", "to_m", "max", "min"});
    Floor floor;
    floor.where = f.file() + ":" + f.key_path();
    floor.detector = f.String("detector");
    if (floor.detector.empty()) throw f.MakeError("detector", "empty");
    floor.metric = f.Choice("metric", GateMetrics());
    if (f.Has("at")) {
      const ConfigNode at = f.Child("at");
      if (!at.IsMap()) throw at.MakeError("", "expected {axis: value, ...}");
      for (const std::string& axis : at.Keys()) {
        if (std::find(kAxes.begin(), kAxes.end(), axis) == kAxes.end()) {
          std::string allowed;
          for (const auto& a : kAxes) allowed += (allowed.empty() ? "" : ", ") + a;
          throw at.MakeError(axis, "not a sweep axis (allowed: " + allowed + ")");
        }
        floor.at[axis] = at.Number(axis);
      }
    }
    if (f.Has("distance_m")) {
      if (floor.at.count("distance_m")) throw f.MakeError("distance_m", "also given in at:");
      floor.at["distance_m"] = f.Number("distance_m", std::nullopt, 0);
    }
    if (f.Has("from_m") != f.Has("to_m")) {
      throw f.MakeError(f.Has("from_m") ? "to_m" : "from_m", "from_m and to_m go together");
    }
    if (f.Has("from_m")) {
      floor.from_m = f.Number("from_m", std::nullopt, 0);
      floor.to_m = f.Number("to_m", std::nullopt, *floor.from_m);
      if (floor.at.count("distance_m")) throw f.MakeError("from_m", "a distance range and a distance_m: give one");
    }
    if (f.Has("max")) floor.max = f.Number("max");
    if (f.Has("min")) floor.min = f.Number("min");
    if (!floor.max && !floor.min) throw f.MakeError("", "a floor needs max or min");
    if (floor.max && floor.min && *floor.min > *floor.max) throw f.MakeError("min", "above max");
    file.floors.push_back(floor);
  }
  if (file.floors.empty()) throw list.MakeError("", "no floors");
  return file;
}

std::vector<FloorVerdict> EvaluateGate(const Summary& summary, const std::vector<Floor>& floors) {
  std::vector<FloorVerdict> verdicts;
  for (const Floor& f : floors) {
    FloorVerdict v;
    v.floor = f;
    for (const auto& [axis, value] : f.at) v.point += (v.point.empty() ? "" : ",") + axis + "=" + Num(value);
    if (f.from_m) v.point += (v.point.empty() ? "" : ",") + std::string("distance_m=") + Num(*f.from_m) + ".." + Num(*f.to_m);
    if (v.point.empty()) v.point = "overall";
    auto it = summary.detectors.find(f.detector);
    if (it == summary.detectors.end()) {
      v.note = "detector not in the summary";
    } else if (f.at.empty() && !f.from_m) {
      v.measured = MetricOf(it->second.overall, f.metric);
    } else {
      constexpr double kValueTol = 1e-9;  // relative, and absolute near 0
      auto matches = [&](const SweepValues& values) {
        for (const auto& [axis, value] : f.at) {
          const double x = SweepAxisValue(values, axis);
          if (!(std::abs(x - value) <= kValueTol * std::max(1.0, std::abs(value)))) return false;
        }
        const double d = values.distance_m;
        return !f.from_m || (d >= *f.from_m - kValueTol && d <= *f.to_m + kValueTol);
      };
      int points = 0, truths = 0, detected = 0;
      double worst = NAN;
      for (const SummaryPoint& p : it->second.points) {
        if (!matches(p.values)) continue;
        ++points;
        truths += p.stats.truths;
        detected += p.stats.detected;
        const double m = MetricOf(p.stats, f.metric);
        if (std::isnan(m)) continue;
        // The worst point: the one nearest to breaking the bound.
        if (std::isnan(worst) || (f.max ? m > worst : m < worst)) worst = m;
      }
      if (points == 0) {
        v.note = "no sweep point at " + v.point;
      } else if (f.metric == "detection_rate") {
        v.measured = truths > 0 ? static_cast<double>(detected) / truths : NAN;
      } else {
        v.measured = worst;
      }
    }
    if (v.note.empty() && std::isnan(v.measured)) v.note = "no value (nothing detected or posed)";
    v.holds = !std::isnan(v.measured) && (!f.max || v.measured <= *f.max) && (!f.min || v.measured >= *f.min);
    verdicts.push_back(v);
  }
  return verdicts;
}

std::string GateTable(const std::vector<FloorVerdict>& verdicts) {
  size_t w_det = 8, w_metric = 6, w_point = 5;
  for (const auto& v : verdicts) {
    w_det = std::max(w_det, v.floor.detector.size());
    w_metric = std::max(w_metric, v.floor.metric.size());
    w_point = std::max(w_point, v.point.size());
  }
  std::string out;
  char line[512];
  std::snprintf(line, sizeof(line), "%-*s  %-*s  %-*s  %12s  %-22s  %s\n", static_cast<int>(w_det), "detector",
                static_cast<int>(w_metric), "metric", static_cast<int>(w_point), "point", "measured", "floor",
                "verdict");
  out += line;
  for (const auto& v : verdicts) {
    const std::string verdict = v.holds ? "pass" : "FAIL" + (v.note.empty() ? "" : " (" + v.note + ")");
    std::snprintf(line, sizeof(line), "%-*s  %-*s  %-*s  %12s  %-22s  %s\n", static_cast<int>(w_det),
                  v.floor.detector.c_str(), static_cast<int>(w_metric), v.floor.metric.c_str(),
                  static_cast<int>(w_point), v.point.c_str(), Num(v.measured).c_str(), BoundText(v.floor).c_str(),
                  verdict.c_str());
    out += line;
  }
  return out;
}

std::string GateJUnitXml(const std::vector<FloorVerdict>& verdicts, const std::string& summary_file) {
  int failures = 0;
  for (const auto& v : verdicts) failures += v.holds ? 0 : 1;
  std::string out = "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n";
  out += "<testsuites tests=\"" + std::to_string(verdicts.size()) + "\" failures=\"" + std::to_string(failures) +
         "\">\n";
  out += "  <testsuite name=\"ringsim gate\" tests=\"" + std::to_string(verdicts.size()) + "\" failures=\"" +
         std::to_string(failures) + "\" errors=\"0\" skipped=\"0\">\n";
  out += "    <properties><property name=\"summary\" value=\"" + XmlEscape(summary_file) + "\"/></properties>\n";
  for (const auto& v : verdicts) {
    out += "    <testcase classname=\"" + XmlEscape(v.floor.detector) + "\" name=\"" +
           XmlEscape(v.floor.metric + " " + v.point) + "\" time=\"0\"";
    if (v.holds) {
      out += "/>\n";
      continue;
    }
    const std::string message = v.floor.detector + " " + v.floor.metric + " at " + v.point + ": measured " +
                                Num(v.measured) + ", floor " + BoundText(v.floor) +
                                (v.note.empty() ? "" : " (" + v.note + ")");
    out += ">\n      <failure message=\"" + XmlEscape(message) + "\" type=\"floor\">" + XmlEscape(v.floor.where) +
           "</failure>\n    </testcase>\n";
  }
  out += "  </testsuite>\n</testsuites>\n";
  return out;
}

}  // namespace ringsim
