#include "validate/summary.h"

#include <array>
#include <cmath>
#include <map>
#include <set>
#include <tuple>

#include "core/error.h"
#include "core/json_io.h"
#include "core/json_reader.h"

namespace ringsim {
namespace {

// Relative deviations of every posed row from its group's reference (the first posed row of
// the group in (frame, marker) order), keyed by the row's position in `rows`.
std::map<size_t, PoseError> RelativeDeviations(const std::vector<FrameRow>& rows) {
  std::map<std::pair<std::string, std::string>, size_t> reference;
  std::map<size_t, PoseError> out;
  for (size_t i = 0; i < rows.size(); ++i) {
    const FrameRow& r = rows[i];
    if (r.group.empty() || !r.has_pose) continue;
    const auto key = std::make_pair(r.detector, r.group);
    auto it = reference.find(key);
    if (it == reference.end()) {
      reference[key] = i;
      continue;
    }
    const FrameRow& ref = rows[it->second];
    out[i] = RelativePoseDeviation(r.estimate, ref.estimate, r.truth, ref.truth);
  }
  return out;
}

// The ring detector's ring shapes of a bucket's rows (paper 5.1, Figs. 6, 7).
struct RingShapeSamples {
  std::array<std::vector<double>, 5> h, dphi, uv;
  std::map<int, std::vector<double>> dphi_by_uv_bin;  // bin k: u/v in [1 + 0.1 k, 1 + 0.1 (k + 1))
  int rule_n = 0, rule_ok = 0;                         // rings with u/v > 1.2; of them dphi < 3 deg

  void Add(const FrameRow& r) {
    for (size_t k = 0; k < 5; ++k) {
      if (std::isfinite(r.ring_h[k])) h[k].push_back(r.ring_h[k]);
      const double d = r.ring_delta_phi_deg[k], ratio = r.ring_u_over_v[k];
      if (std::isfinite(d)) dphi[k].push_back(d);
      if (std::isfinite(ratio)) uv[k].push_back(ratio);
      if (std::isfinite(d) && std::isfinite(ratio)) {
        dphi_by_uv_bin[static_cast<int>(std::floor(std::max(0.0, ratio - 1.0) / 0.1))].push_back(d);
        if (ratio > 1.2) {
          ++rule_n;
          rule_ok += d < 3.0;
        }
      }
    }
  }

  // Only when the detector measured them.
  std::optional<RingShapesSummary> Summary() const {
    bool any_shape = false;
    for (size_t k = 0; k < 5; ++k) any_shape |= !h[k].empty() || !dphi[k].empty();
    if (!any_shape) return std::nullopt;
    RingShapesSummary shapes;
    std::vector<double> all_h;
    for (size_t k = 0; k < 5; ++k) {
      shapes.rings[k] = {ComputeStats(h[k]), ComputeStats(dphi[k]), ComputeStats(uv[k])};
      all_h.insert(all_h.end(), h[k].begin(), h[k].end());
    }
    for (const auto& [bin, values] : dphi_by_uv_bin) {
      const Stats st = ComputeStats(values);
      shapes.delta_phi_by_u_over_v.push_back({1.0 + 0.1 * bin, 1.0 + 0.1 * (bin + 1), st.n, st.mean, st.max});
    }
    shapes.h = ComputeStats(all_h);
    shapes.rule_n = rule_n;
    shapes.rule_delta_phi_below_3_deg = rule_ok;
    shapes.rule_fraction = rule_n ? static_cast<double>(rule_ok) / rule_n : NAN;
    return shapes;
  }
};

// The pose errors of a bucket's posed rows: against the truth, the arm, and (relative) the
// group's reference row.
struct PoseErrorSamples {
  std::vector<double> t_err, r_err, rel_pct, arm_t, arm_r;
  std::vector<Eigen::Vector3d> t_axes, r_axes;
  std::vector<double> rel_t, rel_r, rel_t_pct;
  std::vector<Eigen::Vector3d> rel_t_axes, rel_r_axes;

  void Add(const FrameRow& r, const PoseError* relative) {
    t_err.push_back(r.error.translation_norm_mm);
    r_err.push_back(r.error.rotation_geodesic_deg);
    t_axes.push_back(r.error.translation_mm);
    r_axes.push_back(r.error.rotation_deg);
    rel_pct.push_back(r.error.translation_norm_mm / (r.distance_m() * 1e3) * 100.0);
    if (r.has_arm) {
      const PoseError a = ComputePoseError(r.estimate, r.arm);
      arm_t.push_back(a.translation_norm_mm);
      arm_r.push_back(a.rotation_geodesic_deg);
    }
    if (relative) {
      rel_t.push_back(relative->translation_norm_mm);
      rel_r.push_back(relative->rotation_geodesic_deg);
      rel_t_axes.push_back(relative->translation_mm);
      rel_r_axes.push_back(relative->rotation_deg);
      rel_t_pct.push_back(relative->translation_norm_mm / (r.distance_m() * 1e3) * 100.0);
    }
  }

  void SummariseInto(SummaryBucket* b) const {
    b->translation_mm = ComputeStats(t_err);
    b->rotation_deg = ComputeStats(r_err);
    b->translation_axes_mm = ComputeBiasSpread(t_axes);
    b->rotation_axes_deg = ComputeBiasSpread(r_axes);
    b->relative_error_pct = ComputeStats(rel_pct);
    RelativeSummary& rel = b->relative;
    rel.n = static_cast<int>(rel_t.size());
    rel.translation_axes_mm = ComputeBiasSpread(rel_t_axes);
    rel.rotation_axes_deg = ComputeBiasSpread(rel_r_axes);
    rel.eq17_translation_mm = rel_t.empty() ? NAN : Eq17Euclidean(rel.translation_axes_mm.mean_abs);
    rel.eq17_rotation_deg = rel_r.empty() ? NAN : Eq17Euclidean(rel.rotation_axes_deg.mean_abs);
    rel.translation_mm = ComputeStats(rel_t);
    rel.rotation_deg = ComputeStats(rel_r);
    rel.translation_pct = ComputeStats(rel_t_pct);
    b->arm.translation_mm = ComputeStats(arm_t);
    b->arm.rotation_deg = ComputeStats(arm_r);
  }
};

SummaryBucket Bucket(const std::vector<FrameRow>& rows, const std::vector<size_t>& indices,
                     const std::map<size_t, PoseError>& relative) {
  std::set<int64_t> frames, over_budget_frames;
  int truths = 0, detected = 0, wrong_ids = 0, false_positives = 0, flips = 0, posed = 0;
  std::vector<double> kp_err, times;
  RingShapeSamples shapes;
  PoseErrorSamples poses;
  for (size_t i : indices) {
    const FrameRow& r = rows[i];
    frames.insert(r.frame);
    if (r.over_budget) over_budget_frames.insert(r.frame);
    false_positives += r.false_positives;
    if (!std::isnan(r.time_ms)) times.push_back(r.time_ms);
    if (r.marker < 0) continue;
    ++truths;
    detected += r.detected;
    wrong_ids += r.wrong_id;
    if (!std::isnan(r.keypoint_error_px)) kp_err.push_back(r.keypoint_error_px);
    shapes.Add(r);
    if (!r.has_pose) continue;
    ++posed;
    flips += r.flip;
    const auto it = relative.find(i);
    poses.Add(r, it != relative.end() ? &it->second : nullptr);
  }
  SummaryBucket b;
  b.frames = static_cast<int64_t>(frames.size());
  b.truths = truths;
  b.detected = detected;
  b.detection_rate = truths ? static_cast<double>(detected) / truths : NAN;
  b.posed = posed;
  b.wrong_ids = wrong_ids;
  b.false_positives = false_positives;
  b.flips = flips;
  b.flip_rate = posed ? static_cast<double>(flips) / posed : NAN;
  poses.SummariseInto(&b);
  b.keypoint_px = ComputeStats(kp_err);
  b.time_ms = ComputeStats(times);
  b.over_budget = static_cast<int>(over_budget_frames.size());
  b.ring_shapes = shapes.Summary();
  return b;
}

// ---- JSON writer ---------------------------------------------------------------------------

nlohmann::json Vec(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }

nlohmann::json BiasSpreadToJson(const BiasSpread& b) {
  return {{"n", b.n}, {"bias", Vec(b.bias)}, {"std", Vec(b.std)}, {"mean_abs", Vec(b.mean_abs)}};
}

nlohmann::json SweepValuesToJson(const SweepValues& s) {
  nlohmann::json j = {{"point", s.point}};
  for (const auto& [key, v] : SweptAxes(s)) j[key] = v;
  return j;
}

nlohmann::json RingShapesToJson(const RingShapesSummary& s) {
  nlohmann::json rings = nlohmann::json::object();
  for (size_t k = 0; k < 5; ++k) {
    const std::string name(1, static_cast<char>('A' + k));
    rings[name] = {{"h", StatsToJson(s.rings[k].h)},
                   {"delta_phi_deg", StatsToJson(s.rings[k].delta_phi_deg)},
                   {"u_over_v", StatsToJson(s.rings[k].u_over_v)}};
  }
  nlohmann::json bins = nlohmann::json::array();
  for (const DeltaPhiBin& b : s.delta_phi_by_u_over_v) {
    bins.push_back({{"u_over_v_from", b.u_over_v_from}, {"u_over_v_to", b.u_over_v_to}, {"n", b.n},
                    {"delta_phi_mean_deg", b.delta_phi_mean_deg}, {"delta_phi_max_deg", b.delta_phi_max_deg}});
  }
  return {{"rings", rings},
          {"h", StatsToJson(s.h)},
          {"delta_phi_by_u_over_v", bins},
          {"rule_u_over_v_above_1_2",
           {{"n", s.rule_n}, {"delta_phi_below_3_deg", s.rule_delta_phi_below_3_deg}, {"fraction", s.rule_fraction}}}};
}

nlohmann::json BucketToJson(const SummaryBucket& b) {
  nlohmann::json j;
  j["frames"] = b.frames;
  j["truths"] = b.truths;
  j["detected"] = b.detected;
  j["detection_rate"] = b.detection_rate;
  j["posed"] = b.posed;
  j["wrong_ids"] = b.wrong_ids;
  j["false_positives"] = b.false_positives;
  j["flips"] = b.flips;
  j["flip_rate"] = b.flip_rate;
  j["translation_mm"] = StatsToJson(b.translation_mm);
  j["rotation_deg"] = StatsToJson(b.rotation_deg);
  j["translation_axes_mm"] = BiasSpreadToJson(b.translation_axes_mm);
  j["rotation_axes_deg"] = BiasSpreadToJson(b.rotation_axes_deg);
  j["keypoint_px"] = StatsToJson(b.keypoint_px);
  j["relative_error_pct"] = StatsToJson(b.relative_error_pct);
  const RelativeSummary& r = b.relative;
  j["relative"] = {{"n", r.n},
                   {"translation_axes_mm", BiasSpreadToJson(r.translation_axes_mm)},
                   {"rotation_axes_deg", BiasSpreadToJson(r.rotation_axes_deg)},
                   {"eq17_translation_mm", r.eq17_translation_mm},
                   {"eq17_rotation_deg", r.eq17_rotation_deg},
                   {"translation_mm", StatsToJson(r.translation_mm)},
                   {"rotation_deg", StatsToJson(r.rotation_deg)},
                   {"translation_pct", StatsToJson(r.translation_pct)}};
  j["arm"] = {{"translation_mm", StatsToJson(b.arm.translation_mm)}, {"rotation_deg", StatsToJson(b.arm.rotation_deg)}};
  j["time_ms"] = StatsToJson(b.time_ms);
  if (b.over_budget) j["over_budget"] = *b.over_budget;
  if (b.ring_shapes) j["ring_shapes"] = RingShapesToJson(*b.ring_shapes);
  return j;
}

// ---- JSON reader ---------------------------------------------------------------------------

Stats StatsFrom(const JsonNode& j) {
  Stats s;
  s.n = j["n"].Int();
  s.mean = j["mean"].NumberOrNull();
  s.median = j["median"].NumberOrNull();
  s.rms = j["rms"].NumberOrNull();
  s.p95 = j["p95"].NumberOrNull();
  s.min = j["min"].NumberOrNull();
  s.max = j["max"].NumberOrNull();
  s.std = j["std"].NumberOrNull();
  return s;
}

BiasSpread BiasSpreadFrom(const JsonNode& j) {
  BiasSpread b;
  b.n = j["n"].Int();
  b.bias = j["bias"].Vector3OrNulls();
  b.std = j["std"].Vector3OrNulls();
  b.mean_abs = j["mean_abs"].Vector3OrNulls();
  return b;
}

SweepValues SweepValuesFrom(const JsonNode& j) {
  SweepValues s;
  s.point = j["point"].Int();
  for (const std::string& key : j.Keys()) {
    if (key == "point") continue;
    double* field = nullptr;
    for (auto [name, p] : std::initializer_list<std::pair<const char*, double*>>{
             {"distance_m", &s.distance_m},   {"yaw_deg", &s.yaw_deg},         {"pitch_deg", &s.pitch_deg},
             {"roll_deg", &s.roll_deg},       {"exposure_us", &s.exposure_us}, {"size_mm", &s.size_mm},
             {"offset_x_mm", &s.offset_x_mm}, {"offset_y_mm", &s.offset_y_mm}, {"width_px", &s.width_px},
             {"height_px", &s.height_px}}) {
      if (key == name) field = p;
    }
    if (!field) j[key].Fail("not a sweep axis");
    *field = j[key].NumberOrNull();
  }
  return s;
}

RingShapesSummary RingShapesFrom(const JsonNode& j) {
  RingShapesSummary s;
  for (size_t k = 0; k < 5; ++k) {
    const JsonNode ring = j["rings"][std::string(1, static_cast<char>('A' + k))];
    s.rings[k] = {StatsFrom(ring["h"]), StatsFrom(ring["delta_phi_deg"]), StatsFrom(ring["u_over_v"])};
  }
  s.h = StatsFrom(j["h"]);
  const JsonNode bins = j["delta_phi_by_u_over_v"];
  for (size_t i = 0; i < bins.ArraySize(); ++i) {
    const JsonNode b = bins[i];
    s.delta_phi_by_u_over_v.push_back({b["u_over_v_from"].NumberOrNull(), b["u_over_v_to"].NumberOrNull(),
                                       b["n"].Int(), b["delta_phi_mean_deg"].NumberOrNull(),
                                       b["delta_phi_max_deg"].NumberOrNull()});
  }
  const JsonNode rule = j["rule_u_over_v_above_1_2"];
  s.rule_n = rule["n"].Int();
  s.rule_delta_phi_below_3_deg = rule["delta_phi_below_3_deg"].Int();
  s.rule_fraction = rule["fraction"].NumberOrNull();
  return s;
}

SummaryBucket BucketFrom(const JsonNode& j) {
  SummaryBucket b;
  b.frames = j["frames"].Integer();
  b.truths = j["truths"].Int();
  b.detected = j["detected"].Int();
  b.detection_rate = j["detection_rate"].NumberOrNull();
  b.posed = j["posed"].Int();
  b.wrong_ids = j["wrong_ids"].Int();
  b.false_positives = j["false_positives"].Int();
  b.flips = j["flips"].Int();
  b.flip_rate = j["flip_rate"].NumberOrNull();
  b.translation_mm = StatsFrom(j["translation_mm"]);
  b.rotation_deg = StatsFrom(j["rotation_deg"]);
  b.translation_axes_mm = BiasSpreadFrom(j["translation_axes_mm"]);
  b.rotation_axes_deg = BiasSpreadFrom(j["rotation_axes_deg"]);
  b.keypoint_px = StatsFrom(j["keypoint_px"]);
  b.relative_error_pct = StatsFrom(j["relative_error_pct"]);
  const JsonNode rel = j["relative"];
  b.relative.n = rel["n"].Int();
  b.relative.translation_axes_mm = BiasSpreadFrom(rel["translation_axes_mm"]);
  b.relative.rotation_axes_deg = BiasSpreadFrom(rel["rotation_axes_deg"]);
  b.relative.eq17_translation_mm = rel["eq17_translation_mm"].NumberOrNull();
  b.relative.eq17_rotation_deg = rel["eq17_rotation_deg"].NumberOrNull();
  b.relative.translation_mm = StatsFrom(rel["translation_mm"]);
  b.relative.rotation_deg = StatsFrom(rel["rotation_deg"]);
  b.relative.translation_pct = StatsFrom(rel["translation_pct"]);
  b.arm.translation_mm = StatsFrom(j["arm"]["translation_mm"]);
  b.arm.rotation_deg = StatsFrom(j["arm"]["rotation_deg"]);
  b.time_ms = StatsFrom(j["time_ms"]);
  if (j.Has("over_budget")) b.over_budget = j["over_budget"].Int();
  if (j.Has("ring_shapes")) b.ring_shapes = RingShapesFrom(j["ring_shapes"]);
  return b;
}

// ---- The error budget (validate/error_budget.h) --------------------------------------------

nlohmann::json MeanRmsToJson(const ErrorBudgetMeanRms& m) { return {{"mean", m.mean}, {"rms", m.rms}}; }
nlohmann::json ShareToJson(const ErrorBudgetShare& s) {
  nlohmann::json j = {{"only_mean", s.only_mean}, {"without_mean", s.without_mean}, {"alone", s.alone},
                      {"marginal", s.marginal}, {"share", s.share}};
  // The interval only when there is one: summaries written before it keep their bytes.
  if (std::isfinite(s.alone_lo) || std::isfinite(s.alone_hi)) {
    j["alone_lo"] = s.alone_lo;
    j["alone_hi"] = s.alone_hi;
    j["alone_pairs"] = s.alone_pairs;
  }
  return j;
}
nlohmann::json TotalToJson(const ErrorBudgetTotal& t) {
  return {{"ideal_mean", t.ideal_mean}, {"lab_mean", t.lab_mean}, {"excess", t.excess}, {"interaction", t.interaction}};
}

nlohmann::json ErrorBudgetToJson(const ErrorBudget& budget) {
  nlohmann::json j;
  j["reference"] = budget.reference;
  j["sources"] = budget.sources;
  j["detectors"] = nlohmann::json::object();
  for (const auto& [name, d] : budget.detectors) {
    nlohmann::json dj;
    dj["conditions"] = nlohmann::json::object();
    for (const auto& [condition, c] : d.conditions) {
      dj["conditions"][condition] = {{"truths", c.truths}, {"detected", c.detected},
                                     {"detection_rate", c.detection_rate}, {"posed", c.posed}, {"flips", c.flips},
                                     {"translation_mm", MeanRmsToJson(c.translation_mm)},
                                     {"rotation_deg", MeanRmsToJson(c.rotation_deg)}};
    }
    nlohmann::json list = nlohmann::json::array();
    for (const ErrorBudgetSource& source : d.sources) {
      list.push_back({{"source", source.source},
                      {"translation_mm", ShareToJson(source.translation_mm)},
                      {"rotation_deg", ShareToJson(source.rotation_deg)}});
    }
    dj["sources"] = list;
    dj["total"] = {{"translation_mm", TotalToJson(d.total_translation_mm)},
                   {"rotation_deg", TotalToJson(d.total_rotation_deg)}};
    j["detectors"][name] = dj;
  }
  return j;
}

ErrorBudgetMeanRms MeanRmsFrom(const JsonNode& j) { return {j["mean"].NumberOrNull(), j["rms"].NumberOrNull()}; }
ErrorBudgetShare ShareFrom(const JsonNode& j) {
  ErrorBudgetShare s{j["only_mean"].NumberOrNull(), j["without_mean"].NumberOrNull(), j["alone"].NumberOrNull(),
                     j["marginal"].NumberOrNull(), j["share"].NumberOrNull()};
  if (j.Has("alone_lo")) {  // summaries written before the intervals have none
    s.alone_lo = j["alone_lo"].NumberOrNull();
    s.alone_hi = j["alone_hi"].NumberOrNull();
    s.alone_pairs = j["alone_pairs"].Int();
  }
  return s;
}
ErrorBudgetTotal TotalFrom(const JsonNode& j) {
  return {j["ideal_mean"].NumberOrNull(), j["lab_mean"].NumberOrNull(), j["excess"].NumberOrNull(),
          j["interaction"].NumberOrNull()};
}

ErrorBudget ErrorBudgetFrom(const JsonNode& j) {
  ErrorBudget budget;
  budget.reference = j["reference"].String();
  const JsonNode sources = j["sources"];
  for (size_t i = 0; i < sources.ArraySize(); ++i) budget.sources.push_back(sources[i].String());
  const JsonNode detectors = j["detectors"];
  for (const std::string& name : detectors.Keys()) {
    const JsonNode dj = detectors[name];
    ErrorBudgetDetector& d = budget.detectors[name];
    const JsonNode conditions = dj["conditions"];
    for (const std::string& condition : conditions.Keys()) {
      const JsonNode c = conditions[condition];
      ErrorBudgetCondition& out = d.conditions[condition];
      out.truths = c["truths"].Int();
      out.detected = c["detected"].Int();
      out.detection_rate = c["detection_rate"].NumberOrNull();
      out.posed = c["posed"].Int();
      out.flips = c["flips"].Int();
      out.translation_mm = MeanRmsFrom(c["translation_mm"]);
      out.rotation_deg = MeanRmsFrom(c["rotation_deg"]);
    }
    const JsonNode list = dj["sources"];
    for (size_t i = 0; i < list.ArraySize(); ++i) {
      const JsonNode e = list[i];
      d.sources.push_back({e["source"].String(), ShareFrom(e["translation_mm"]), ShareFrom(e["rotation_deg"])});
    }
    d.total_translation_mm = TotalFrom(dj["total"]["translation_mm"]);
    d.total_rotation_deg = TotalFrom(dj["total"]["rotation_deg"]);
  }
  return budget;
}

// ---- Equality (NaN equals NaN: a summary's "no value") -------------------------------------

bool Eq(double a, double b) { return (std::isnan(a) && std::isnan(b)) || a == b; }
bool Eq(int a, int b) { return a == b; }
bool Eq(int64_t a, int64_t b) { return a == b; }
bool Eq(uint64_t a, uint64_t b) { return a == b; }
bool Eq(const std::string& a, const std::string& b) { return a == b; }
bool Eq(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return Eq(a.x(), b.x()) && Eq(a.y(), b.y()) && Eq(a.z(), b.z());
}
// Every overload is declared before the templates that call them (unqualified calls in a
// template find functions of this unnamed namespace only if declared before it).
bool Eq(const Stats& a, const Stats& b);
bool Eq(const BiasSpread& a, const BiasSpread& b);
bool Eq(const SweepValues& a, const SweepValues& b);
bool Eq(const RingShapeStats& a, const RingShapeStats& b);
bool Eq(const DeltaPhiBin& a, const DeltaPhiBin& b);
bool Eq(const RingShapesSummary& a, const RingShapesSummary& b);
bool Eq(const RelativeSummary& a, const RelativeSummary& b);
bool Eq(const ArmSummary& a, const ArmSummary& b);
bool Eq(const SummaryBucket& a, const SummaryBucket& b);
bool Eq(const SummaryPoint& a, const SummaryPoint& b);
bool Eq(const DetectorSummary& a, const DetectorSummary& b);
bool Eq(const ErrorBudgetMeanRms& a, const ErrorBudgetMeanRms& b);
bool Eq(const ErrorBudgetCondition& a, const ErrorBudgetCondition& b);
bool Eq(const ErrorBudgetShare& a, const ErrorBudgetShare& b);
bool Eq(const ErrorBudgetSource& a, const ErrorBudgetSource& b);
bool Eq(const ErrorBudgetTotal& a, const ErrorBudgetTotal& b);
bool Eq(const ErrorBudgetDetector& a, const ErrorBudgetDetector& b);
bool Eq(const ErrorBudget& a, const ErrorBudget& b);
template <typename T>
bool Eq(const std::optional<T>& a, const std::optional<T>& b);
template <typename T>
bool Eq(const std::vector<T>& a, const std::vector<T>& b);
template <typename T, size_t N>
bool Eq(const std::array<T, N>& a, const std::array<T, N>& b);
template <typename K, typename V>
bool Eq(const std::map<K, V>& a, const std::map<K, V>& b);
template <typename... T, size_t... I>
bool EqTuple(const std::tuple<const T&...>& a, const std::tuple<const T&...>& b, std::index_sequence<I...>) {
  return (Eq(std::get<I>(a), std::get<I>(b)) && ...);
}
template <typename... T>
bool EqTuple(const std::tuple<const T&...>& a, const std::tuple<const T&...>& b) {
  return EqTuple(a, b, std::index_sequence_for<T...>());
}
bool Eq(const Stats& a, const Stats& b) {
  auto f = [](const Stats& s) { return std::tie(s.n, s.mean, s.median, s.rms, s.p95, s.min, s.max, s.std); };
  return EqTuple(f(a), f(b));
}
bool Eq(const BiasSpread& a, const BiasSpread& b) {
  auto f = [](const BiasSpread& s) { return std::tie(s.n, s.bias, s.std, s.mean_abs); };
  return EqTuple(f(a), f(b));
}
bool Eq(const SweepValues& a, const SweepValues& b) {
  auto f = [](const SweepValues& s) {
    return std::tie(s.point, s.distance_m, s.yaw_deg, s.pitch_deg, s.roll_deg, s.exposure_us, s.size_mm,
                    s.offset_x_mm, s.offset_y_mm, s.width_px, s.height_px);
  };
  return EqTuple(f(a), f(b));
}
bool Eq(const RingShapeStats& a, const RingShapeStats& b) {
  return Eq(a.h, b.h) && Eq(a.delta_phi_deg, b.delta_phi_deg) && Eq(a.u_over_v, b.u_over_v);
}
bool Eq(const DeltaPhiBin& a, const DeltaPhiBin& b) {
  auto f = [](const DeltaPhiBin& s) {
    return std::tie(s.u_over_v_from, s.u_over_v_to, s.n, s.delta_phi_mean_deg, s.delta_phi_max_deg);
  };
  return EqTuple(f(a), f(b));
}
bool Eq(const RingShapesSummary& a, const RingShapesSummary& b) {
  auto f = [](const RingShapesSummary& s) {
    return std::tie(s.rings, s.h, s.delta_phi_by_u_over_v, s.rule_n, s.rule_delta_phi_below_3_deg, s.rule_fraction);
  };
  return EqTuple(f(a), f(b));
}
bool Eq(const RelativeSummary& a, const RelativeSummary& b) {
  auto f = [](const RelativeSummary& s) {
    return std::tie(s.n, s.translation_axes_mm, s.rotation_axes_deg, s.eq17_translation_mm, s.eq17_rotation_deg,
                    s.translation_mm, s.rotation_deg, s.translation_pct);
  };
  return EqTuple(f(a), f(b));
}
bool Eq(const ArmSummary& a, const ArmSummary& b) {
  return Eq(a.translation_mm, b.translation_mm) && Eq(a.rotation_deg, b.rotation_deg);
}
bool Eq(const SummaryBucket& a, const SummaryBucket& b) {
  auto f = [](const SummaryBucket& s) {
    return std::tie(s.frames, s.truths, s.detected, s.detection_rate, s.posed, s.wrong_ids, s.false_positives,
                    s.flips, s.flip_rate, s.translation_mm, s.rotation_deg, s.translation_axes_mm,
                    s.rotation_axes_deg, s.keypoint_px, s.relative_error_pct, s.relative, s.arm, s.time_ms,
                    s.over_budget, s.ring_shapes);
  };
  return EqTuple(f(a), f(b));
}
bool Eq(const SummaryPoint& a, const SummaryPoint& b) {
  return Eq(a.stats, b.stats) && Eq(a.values, b.values) && a.group == b.group;
}
bool Eq(const DetectorSummary& a, const DetectorSummary& b) {
  return a.family == b.family && a.source == b.source && Eq(a.overall, b.overall) && Eq(a.points, b.points);
}
bool Eq(const ErrorBudgetMeanRms& a, const ErrorBudgetMeanRms& b) { return Eq(a.mean, b.mean) && Eq(a.rms, b.rms); }
bool Eq(const ErrorBudgetCondition& a, const ErrorBudgetCondition& b) {
  auto f = [](const ErrorBudgetCondition& s) {
    return std::tie(s.truths, s.detected, s.detection_rate, s.posed, s.flips, s.translation_mm, s.rotation_deg);
  };
  return EqTuple(f(a), f(b));
}
bool Eq(const ErrorBudgetShare& a, const ErrorBudgetShare& b) {
  auto f = [](const ErrorBudgetShare& s) {
    return std::tie(s.only_mean, s.without_mean, s.alone, s.marginal, s.share, s.alone_lo, s.alone_hi, s.alone_pairs);
  };
  return EqTuple(f(a), f(b));
}
bool Eq(const ErrorBudgetSource& a, const ErrorBudgetSource& b) {
  return a.source == b.source && Eq(a.translation_mm, b.translation_mm) && Eq(a.rotation_deg, b.rotation_deg);
}
bool Eq(const ErrorBudgetTotal& a, const ErrorBudgetTotal& b) {
  auto f = [](const ErrorBudgetTotal& s) { return std::tie(s.ideal_mean, s.lab_mean, s.excess, s.interaction); };
  return EqTuple(f(a), f(b));
}
bool Eq(const ErrorBudgetDetector& a, const ErrorBudgetDetector& b) {
  return Eq(a.conditions, b.conditions) && Eq(a.sources, b.sources) && Eq(a.total_translation_mm, b.total_translation_mm) &&
         Eq(a.total_rotation_deg, b.total_rotation_deg);
}
bool Eq(const ErrorBudget& a, const ErrorBudget& b) {
  return a.reference == b.reference && a.sources == b.sources && Eq(a.detectors, b.detectors);
}
template <typename T>
bool Eq(const std::optional<T>& a, const std::optional<T>& b) {
  return a.has_value() == b.has_value() && (!a || Eq(*a, *b));
}
template <typename T>
bool Eq(const std::vector<T>& a, const std::vector<T>& b) {
  if (a.size() != b.size()) return false;
  for (size_t i = 0; i < a.size(); ++i) {
    if (!Eq(a[i], b[i])) return false;
  }
  return true;
}
template <typename T, size_t N>
bool Eq(const std::array<T, N>& a, const std::array<T, N>& b) {
  for (size_t i = 0; i < N; ++i) {
    if (!Eq(a[i], b[i])) return false;
  }
  return true;
}
template <typename K, typename V>
bool Eq(const std::map<K, V>& a, const std::map<K, V>& b) {
  if (a.size() != b.size()) return false;
  for (auto ia = a.begin(), ib = b.begin(); ia != a.end(); ++ia, ++ib) {
    if (ia->first != ib->first || !Eq(ia->second, ib->second)) return false;
  }
  return true;
}

}  // namespace

double SweepAxisValue(const SweepValues& v, const std::string& axis) {
  for (const auto& [key, value] : SweptAxes(v)) {
    if (key == axis) return value;
  }
  return NAN;
}

std::vector<std::pair<std::string, double>> SweptAxes(const SweepValues& v) {
  // summary.json's key order (nlohmann::json objects are sorted by key).
  const std::pair<const char*, double> all[] = {
      {"distance_m", v.distance_m},   {"exposure_us", v.exposure_us}, {"height_px", v.height_px},
      {"offset_x_mm", v.offset_x_mm}, {"offset_y_mm", v.offset_y_mm}, {"pitch_deg", v.pitch_deg},
      {"roll_deg", v.roll_deg},       {"size_mm", v.size_mm},         {"width_px", v.width_px},
      {"yaw_deg", v.yaw_deg}};
  std::vector<std::pair<std::string, double>> out;
  for (const auto& [key, value] : all) {
    if (!std::isnan(value)) out.emplace_back(key, value);
  }
  return out;
}

const DetectorSummary* DetectorOfFamily(const Summary& summary, const std::string& family) {
  const DetectorSummary* det = nullptr;
  for (const auto& [name, d] : summary.detectors) {
    if (d.family == family && (!det || name == family)) det = &d;
  }
  return det;
}

nlohmann::json StatsToJson(const Stats& s) {
  return {{"n", s.n},       {"mean", s.mean}, {"median", s.median}, {"rms", s.rms},
          {"p95", s.p95},   {"min", s.min},   {"max", s.max},       {"std", s.std}};
}

Summary ComputeSummary(std::vector<FrameRow> rows, const SummaryInfo& info) {
  SortRows(&rows);
  const auto relative = RelativeDeviations(rows);
  std::map<std::string, std::vector<size_t>> by_detector;
  std::map<std::string, std::map<int, std::vector<size_t>>> by_point;
  std::set<int64_t> frames;
  for (size_t i = 0; i < rows.size(); ++i) {
    by_detector[rows[i].detector].push_back(i);
    by_point[rows[i].detector][rows[i].sweep.point].push_back(i);
    frames.insert(rows[i].frame);
  }
  Summary s;
  s.experiment = info.experiment;
  s.config = info.config;
  s.seed = info.seed;
  s.planned_frames = info.planned_frames;
  s.frames = static_cast<int64_t>(frames.size());
  s.rows = static_cast<int64_t>(rows.size());
  s.overrides = info.overrides;
  for (const auto& [detector, indices] : by_detector) {
    DetectorSummary& d = s.detectors[detector];
    d.family = rows[indices.front()].family;
    d.overall = Bucket(rows, indices, relative);
    for (const auto& [point, point_indices] : by_point[detector]) {
      const FrameRow& first = rows[point_indices.front()];
      d.points.push_back({Bucket(rows, point_indices, relative), first.sweep, first.group});
    }
  }
  // Sweeps with `error_budget: true` (validate/error_budget.h).
  s.error_budget = ComputeErrorBudget(rows);
  return s;
}

nlohmann::json SummaryToJson(const Summary& s) {
  nlohmann::json j;
  j["schema"] = s.schema;
  j["experiment"] = s.experiment;
  j["config"] = s.config;
  j["seed"] = s.seed;
  j["planned_frames"] = s.planned_frames;
  if (!s.overrides.empty()) j["overrides"] = s.overrides;
  j["frames"] = s.frames;
  j["rows"] = s.rows;
  j["detectors"] = nlohmann::json::object();
  for (const auto& [name, d] : s.detectors) {
    nlohmann::json dj;
    dj["family"] = d.family;
    if (!d.source.empty()) dj["source"] = d.source;
    dj["overall"] = BucketToJson(d.overall);
    dj["points"] = nlohmann::json::array();
    for (const SummaryPoint& p : d.points) {
      nlohmann::json pj = BucketToJson(p.stats);
      pj["values"] = SweepValuesToJson(p.values);
      pj["group"] = p.group;
      dj["points"].push_back(pj);
    }
    j["detectors"][name] = dj;
  }
  if (s.error_budget) j["error_budget"] = ErrorBudgetToJson(*s.error_budget);
  return j;
}

std::string SummaryJsonText(const Summary& summary) { return SummaryToJson(summary).dump(2) + "\n"; }

Summary SummaryFromJson(const nlohmann::json& json, const std::string& file) {
  const JsonNode j(json, file);
  Summary s;
  s.schema = j["schema"].String();
  if (s.schema != "ringsim.summary/1") throw Error(file, "schema", "expected \"ringsim.summary/1\", got \"" + s.schema + "\"");
  s.experiment = j["experiment"].String();
  s.config = j["config"].String();
  s.seed = j["seed"].Unsigned();
  s.planned_frames = j["planned_frames"].Integer();
  if (j.Has("overrides")) {
    const JsonNode overrides = j["overrides"];
    for (size_t i = 0; i < overrides.ArraySize(); ++i) s.overrides.push_back(overrides[i].String());
  }
  s.frames = j["frames"].Integer();
  s.rows = j["rows"].Integer();
  const JsonNode detectors = j["detectors"];
  for (const std::string& name : detectors.Keys()) {
    const JsonNode dj = detectors[name];
    DetectorSummary& d = s.detectors[name];
    d.family = dj["family"].String();
    if (dj.Has("source")) d.source = dj["source"].String();
    d.overall = BucketFrom(dj["overall"]);
    const JsonNode points = dj["points"];
    for (size_t i = 0; i < points.ArraySize(); ++i) {
      const JsonNode p = points[i];
      d.points.push_back({BucketFrom(p), SweepValuesFrom(p["values"]), p["group"].String()});
    }
  }
  if (j.Has("error_budget")) s.error_budget = ErrorBudgetFrom(j["error_budget"]);
  return s;
}

Summary LoadSummaryFile(const std::string& path) { return SummaryFromJson(LoadJsonFile(path), path); }

bool operator==(const Summary& a, const Summary& b) {
  auto f = [](const Summary& s) {
    return std::tie(s.schema, s.experiment, s.config, s.seed, s.planned_frames, s.overrides, s.frames, s.rows);
  };
  return EqTuple(f(a), f(b)) && Eq(a.detectors, b.detectors) && Eq(a.error_budget, b.error_budget);
}

}  // namespace ringsim
