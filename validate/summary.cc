#include "validate/summary.h"

#include <array>
#include <cmath>
#include <map>
#include <set>
#include <tuple>
#include <type_traits>
#include <utility>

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

// ---- One field list per struct -------------------------------------------------------------
//
// FieldsOf(T*) lists a struct's fields with their summary.json keys, in declaration order:
// the one list that equality, the JSON writer and the JSON reader are made from, so a field
// added to a struct is compared, written and read once it is listed. A struct whose JSON is
// not one key per field (the sweep values, the rings by letter, the budget's interval and
// totals, the points and detectors) has its own writer and reader below; its equality still
// comes from its list.

template <typename S, typename T>
struct Field {
  const char* key;
  T S::*member;
};
template <typename S, typename T>
constexpr Field<S, T> F(const char* key, T S::*member) {
  return {key, member};
}

auto FieldsOf(const Stats*) {
  return std::make_tuple(F("n", &Stats::n), F("mean", &Stats::mean), F("median", &Stats::median),
                         F("rms", &Stats::rms), F("p95", &Stats::p95), F("min", &Stats::min), F("max", &Stats::max),
                         F("std", &Stats::std));
}
auto FieldsOf(const BiasSpread*) {
  return std::make_tuple(F("n", &BiasSpread::n), F("bias", &BiasSpread::bias), F("std", &BiasSpread::std),
                         F("mean_abs", &BiasSpread::mean_abs));
}
auto FieldsOf(const SweepValues*) {
  using V = SweepValues;
  return std::make_tuple(F("point", &V::point), F("distance_m", &V::distance_m), F("yaw_deg", &V::yaw_deg),
                         F("pitch_deg", &V::pitch_deg), F("roll_deg", &V::roll_deg),
                         F("exposure_us", &V::exposure_us), F("size_mm", &V::size_mm),
                         F("offset_x_mm", &V::offset_x_mm), F("offset_y_mm", &V::offset_y_mm),
                         F("width_px", &V::width_px), F("height_px", &V::height_px));
}
auto FieldsOf(const RingShapeStats*) {
  return std::make_tuple(F("h", &RingShapeStats::h), F("delta_phi_deg", &RingShapeStats::delta_phi_deg),
                         F("u_over_v", &RingShapeStats::u_over_v));
}
auto FieldsOf(const DeltaPhiBin*) {
  using B = DeltaPhiBin;
  return std::make_tuple(F("u_over_v_from", &B::u_over_v_from), F("u_over_v_to", &B::u_over_v_to), F("n", &B::n),
                         F("delta_phi_mean_deg", &B::delta_phi_mean_deg),
                         F("delta_phi_max_deg", &B::delta_phi_max_deg));
}
auto FieldsOf(const RingShapesSummary*) {
  using R = RingShapesSummary;
  return std::make_tuple(F("rings", &R::rings), F("h", &R::h), F("delta_phi_by_u_over_v", &R::delta_phi_by_u_over_v),
                         F("n", &R::rule_n), F("delta_phi_below_3_deg", &R::rule_delta_phi_below_3_deg),
                         F("fraction", &R::rule_fraction));
}
auto FieldsOf(const RelativeSummary*) {
  using R = RelativeSummary;
  return std::make_tuple(F("n", &R::n), F("translation_axes_mm", &R::translation_axes_mm),
                         F("rotation_axes_deg", &R::rotation_axes_deg),
                         F("eq17_translation_mm", &R::eq17_translation_mm),
                         F("eq17_rotation_deg", &R::eq17_rotation_deg), F("translation_mm", &R::translation_mm),
                         F("rotation_deg", &R::rotation_deg), F("translation_pct", &R::translation_pct));
}
auto FieldsOf(const ArmSummary*) {
  return std::make_tuple(F("translation_mm", &ArmSummary::translation_mm), F("rotation_deg", &ArmSummary::rotation_deg));
}
auto FieldsOf(const SummaryBucket*) {
  using B = SummaryBucket;
  return std::make_tuple(
      F("frames", &B::frames), F("truths", &B::truths), F("detected", &B::detected),
      F("detection_rate", &B::detection_rate), F("posed", &B::posed), F("wrong_ids", &B::wrong_ids),
      F("false_positives", &B::false_positives), F("flips", &B::flips), F("flip_rate", &B::flip_rate),
      F("translation_mm", &B::translation_mm), F("rotation_deg", &B::rotation_deg),
      F("translation_axes_mm", &B::translation_axes_mm), F("rotation_axes_deg", &B::rotation_axes_deg),
      F("keypoint_px", &B::keypoint_px), F("relative_error_pct", &B::relative_error_pct),
      F("relative", &B::relative), F("arm", &B::arm), F("time_ms", &B::time_ms), F("over_budget", &B::over_budget),
      F("ring_shapes", &B::ring_shapes));
}
auto FieldsOf(const SummaryPoint*) {
  return std::make_tuple(F("stats", &SummaryPoint::stats), F("values", &SummaryPoint::values),
                         F("group", &SummaryPoint::group));
}
auto FieldsOf(const DetectorSummary*) {
  using D = DetectorSummary;
  return std::make_tuple(F("family", &D::family), F("source", &D::source), F("overall", &D::overall),
                         F("points", &D::points));
}
auto FieldsOf(const ErrorBudgetMeanRms*) {
  return std::make_tuple(F("mean", &ErrorBudgetMeanRms::mean), F("rms", &ErrorBudgetMeanRms::rms));
}
auto FieldsOf(const ErrorBudgetCondition*) {
  using C = ErrorBudgetCondition;
  return std::make_tuple(F("truths", &C::truths), F("detected", &C::detected), F("detection_rate", &C::detection_rate),
                         F("posed", &C::posed), F("flips", &C::flips), F("translation_mm", &C::translation_mm),
                         F("rotation_deg", &C::rotation_deg));
}
auto FieldsOf(const ErrorBudgetShare*) {
  using S = ErrorBudgetShare;
  return std::make_tuple(F("only_mean", &S::only_mean), F("without_mean", &S::without_mean), F("alone", &S::alone),
                         F("marginal", &S::marginal), F("share", &S::share), F("alone_lo", &S::alone_lo),
                         F("alone_hi", &S::alone_hi), F("alone_pairs", &S::alone_pairs));
}
auto FieldsOf(const ErrorBudgetSource*) {
  using S = ErrorBudgetSource;
  return std::make_tuple(F("source", &S::source), F("translation_mm", &S::translation_mm),
                         F("rotation_deg", &S::rotation_deg));
}
auto FieldsOf(const ErrorBudgetTotal*) {
  using T = ErrorBudgetTotal;
  return std::make_tuple(F("ideal_mean", &T::ideal_mean), F("lab_mean", &T::lab_mean), F("excess", &T::excess),
                         F("interaction", &T::interaction));
}
auto FieldsOf(const ErrorBudgetDetector*) {
  using D = ErrorBudgetDetector;
  return std::make_tuple(F("conditions", &D::conditions), F("sources", &D::sources),
                         F("translation_mm", &D::total_translation_mm), F("rotation_deg", &D::total_rotation_deg));
}
auto FieldsOf(const ErrorBudget*) {
  return std::make_tuple(F("reference", &ErrorBudget::reference), F("sources", &ErrorBudget::sources),
                         F("detectors", &ErrorBudget::detectors));
}
auto FieldsOf(const Summary*) {
  return std::make_tuple(F("schema", &Summary::schema), F("experiment", &Summary::experiment),
                         F("config", &Summary::config), F("seed", &Summary::seed),
                         F("planned_frames", &Summary::planned_frames), F("overrides", &Summary::overrides),
                         F("frames", &Summary::frames), F("rows", &Summary::rows), F("detectors", &Summary::detectors),
                         F("error_budget", &Summary::error_budget));
}

template <typename T, typename = void>
struct HasFields : std::false_type {};
template <typename T>
struct HasFields<T, std::void_t<decltype(FieldsOf(static_cast<const T*>(nullptr)))>> : std::true_type {};
template <typename T>
using IfFields = std::enable_if_t<HasFields<T>::value, int>;

// Calls visit(key, member pointer) for each field of T, in its list's order.
template <typename T, typename Visit>
void ForEachField(Visit&& visit) {
  std::apply([&](const auto&... field) { (visit(field.key, field.member), ...); },
             FieldsOf(static_cast<const T*>(nullptr)));
}

// ---- Equality (NaN equals NaN: a summary's "no value") -------------------------------------

// Every overload is declared before the templates that call them (unqualified calls in a
// template find functions of this unnamed namespace only if declared before it).
bool Eq(double a, double b) { return (std::isnan(a) && std::isnan(b)) || a == b; }
bool Eq(int a, int b) { return a == b; }
bool Eq(int64_t a, int64_t b) { return a == b; }
bool Eq(uint64_t a, uint64_t b) { return a == b; }
bool Eq(const std::string& a, const std::string& b) { return a == b; }
bool Eq(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return Eq(a.x(), b.x()) && Eq(a.y(), b.y()) && Eq(a.z(), b.z());
}
template <typename T, IfFields<T> = 0>
bool Eq(const T& a, const T& b);
template <typename T>
bool Eq(const std::optional<T>& a, const std::optional<T>& b);
template <typename T>
bool Eq(const std::vector<T>& a, const std::vector<T>& b);
template <typename T, size_t N>
bool Eq(const std::array<T, N>& a, const std::array<T, N>& b);
template <typename K, typename V>
bool Eq(const std::map<K, V>& a, const std::map<K, V>& b);

template <typename T, IfFields<T>>
bool Eq(const T& a, const T& b) {
  bool same = true;
  ForEachField<T>([&](const char*, auto member) { same = same && Eq(a.*member, b.*member); });
  return same;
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

// ---- JSON writer ---------------------------------------------------------------------------
//
// NaN is written as a number and dumped as null.

nlohmann::json ToJson(double v) { return v; }
nlohmann::json ToJson(int v) { return v; }
nlohmann::json ToJson(int64_t v) { return v; }
nlohmann::json ToJson(const std::string& v) { return v; }
nlohmann::json ToJson(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }
nlohmann::json ToJson(const SweepValues& s);
nlohmann::json ToJson(const RingShapesSummary& s);
nlohmann::json ToJson(const ErrorBudgetShare& s);
nlohmann::json ToJson(const ErrorBudgetDetector& d);
nlohmann::json ToJson(const SummaryPoint& p);
nlohmann::json ToJson(const DetectorSummary& d);
template <typename T, IfFields<T> = 0>
nlohmann::json ToJson(const T& s);
template <typename T>
nlohmann::json ToJson(const std::vector<T>& v);
template <typename T>
nlohmann::json ToJson(const std::map<std::string, T>& m);

// A field's key and value; an absent optional writes no key.
template <typename T>
void WriteField(nlohmann::json* j, const char* key, const T& v) {
  (*j)[key] = ToJson(v);
}
template <typename T>
void WriteField(nlohmann::json* j, const char* key, const std::optional<T>& v) {
  if (v) (*j)[key] = ToJson(*v);
}

template <typename T, IfFields<T>>
nlohmann::json ToJson(const T& s) {
  nlohmann::json j = nlohmann::json::object();
  ForEachField<T>([&](const char* key, auto member) { WriteField(&j, key, s.*member); });
  return j;
}
template <typename T>
nlohmann::json ToJson(const std::vector<T>& v) {
  nlohmann::json j = nlohmann::json::array();
  for (const T& x : v) j.push_back(ToJson(x));
  return j;
}
template <typename T>
nlohmann::json ToJson(const std::map<std::string, T>& m) {
  nlohmann::json j = nlohmann::json::object();
  for (const auto& [key, x] : m) j[key] = ToJson(x);
  return j;
}

// Only the swept axes (not NaN), beside the point.
nlohmann::json ToJson(const SweepValues& s) {
  nlohmann::json j = {{"point", s.point}};
  for (const auto& [key, v] : SweptAxes(s)) j[key] = v;
  return j;
}

// The rings by letter; the paper's rule as one object.
nlohmann::json ToJson(const RingShapesSummary& s) {
  nlohmann::json rings = nlohmann::json::object();
  for (size_t k = 0; k < 5; ++k) rings[std::string(1, static_cast<char>('A' + k))] = ToJson(s.rings[k]);
  return {{"rings", rings},
          {"h", ToJson(s.h)},
          {"delta_phi_by_u_over_v", ToJson(s.delta_phi_by_u_over_v)},
          {"rule_u_over_v_above_1_2",
           {{"n", s.rule_n}, {"delta_phi_below_3_deg", s.rule_delta_phi_below_3_deg}, {"fraction", s.rule_fraction}}}};
}

// The interval only when there is one: summaries written before it keep their bytes.
nlohmann::json ToJson(const ErrorBudgetShare& s) {
  nlohmann::json j = {{"only_mean", s.only_mean}, {"without_mean", s.without_mean}, {"alone", s.alone},
                      {"marginal", s.marginal}, {"share", s.share}};
  if (std::isfinite(s.alone_lo) || std::isfinite(s.alone_hi)) {
    j["alone_lo"] = s.alone_lo;
    j["alone_hi"] = s.alone_hi;
    j["alone_pairs"] = s.alone_pairs;
  }
  return j;
}

// The totals as one object {translation_mm, rotation_deg}.
nlohmann::json ToJson(const ErrorBudgetDetector& d) {
  return {{"conditions", ToJson(d.conditions)},
          {"sources", ToJson(d.sources)},
          {"total", {{"translation_mm", ToJson(d.total_translation_mm)}, {"rotation_deg", ToJson(d.total_rotation_deg)}}}};
}

// A point is its bucket's keys with its values and group beside them.
nlohmann::json ToJson(const SummaryPoint& p) {
  nlohmann::json j = ToJson(p.stats);
  j["values"] = ToJson(p.values);
  j["group"] = p.group;
  return j;
}

// `source` only for a user's detector.
nlohmann::json ToJson(const DetectorSummary& d) {
  nlohmann::json j;
  j["family"] = d.family;
  if (!d.source.empty()) j["source"] = d.source;
  j["overall"] = ToJson(d.overall);
  j["points"] = nlohmann::json::array();
  for (const SummaryPoint& p : d.points) j["points"].push_back(ToJson(p));
  return j;
}

// ---- JSON reader ---------------------------------------------------------------------------

void Read(const JsonNode& j, double* v) { *v = j.NumberOrNull(); }
void Read(const JsonNode& j, int* v) { *v = j.Int(); }
void Read(const JsonNode& j, int64_t* v) { *v = j.Integer(); }
void Read(const JsonNode& j, std::string* v) { *v = j.String(); }
void Read(const JsonNode& j, Eigen::Vector3d* v) { *v = j.Vector3OrNulls(); }
void Read(const JsonNode& j, SweepValues* s);
void Read(const JsonNode& j, RingShapesSummary* s);
void Read(const JsonNode& j, ErrorBudgetShare* s);
void Read(const JsonNode& j, ErrorBudgetDetector* d);
void Read(const JsonNode& j, SummaryPoint* p);
void Read(const JsonNode& j, DetectorSummary* d);
template <typename T, IfFields<T> = 0>
void Read(const JsonNode& j, T* s);
template <typename T>
void Read(const JsonNode& j, std::vector<T>* v);
template <typename T>
void Read(const JsonNode& j, std::map<std::string, T>* m);

// A field's value from its key; an optional is read only when the key is there.
template <typename T>
void ReadField(const JsonNode& j, const char* key, T* v) {
  Read(j[key], v);
}
template <typename T>
void ReadField(const JsonNode& j, const char* key, std::optional<T>* v) {
  if (!j.Has(key)) return;
  T value;
  Read(j[key], &value);
  *v = std::move(value);
}

template <typename T, IfFields<T>>
void Read(const JsonNode& j, T* s) {
  ForEachField<T>([&](const char* key, auto member) { ReadField(j, key, &(s->*member)); });
}
template <typename T>
void Read(const JsonNode& j, std::vector<T>* v) {
  for (size_t i = 0; i < j.ArraySize(); ++i) {
    T x;
    Read(j[i], &x);
    v->push_back(std::move(x));
  }
}
template <typename T>
void Read(const JsonNode& j, std::map<std::string, T>* m) {
  for (const std::string& key : j.Keys()) Read(j[key], &(*m)[key]);
}

void Read(const JsonNode& j, SweepValues* s) {
  s->point = j["point"].Int();
  for (const std::string& key : j.Keys()) {
    if (key == "point") continue;
    double* field = nullptr;
    ForEachField<SweepValues>([&](const char* name, auto member) {
      if constexpr (std::is_same_v<std::decay_t<decltype(s->*member)>, double>) {
        if (key == name) field = &(s->*member);
      }
    });
    if (!field) j[key].Fail("not a sweep axis");
    *field = j[key].NumberOrNull();
  }
}

void Read(const JsonNode& j, RingShapesSummary* s) {
  for (size_t k = 0; k < 5; ++k) Read(j["rings"][std::string(1, static_cast<char>('A' + k))], &s->rings[k]);
  Read(j["h"], &s->h);
  Read(j["delta_phi_by_u_over_v"], &s->delta_phi_by_u_over_v);
  const JsonNode rule = j["rule_u_over_v_above_1_2"];
  s->rule_n = rule["n"].Int();
  s->rule_delta_phi_below_3_deg = rule["delta_phi_below_3_deg"].Int();
  s->rule_fraction = rule["fraction"].NumberOrNull();
}

void Read(const JsonNode& j, ErrorBudgetShare* s) {
  s->only_mean = j["only_mean"].NumberOrNull();
  s->without_mean = j["without_mean"].NumberOrNull();
  s->alone = j["alone"].NumberOrNull();
  s->marginal = j["marginal"].NumberOrNull();
  s->share = j["share"].NumberOrNull();
  if (j.Has("alone_lo")) {  // summaries written before the intervals have none
    s->alone_lo = j["alone_lo"].NumberOrNull();
    s->alone_hi = j["alone_hi"].NumberOrNull();
    s->alone_pairs = j["alone_pairs"].Int();
  }
}

void Read(const JsonNode& j, ErrorBudgetDetector* d) {
  Read(j["conditions"], &d->conditions);
  Read(j["sources"], &d->sources);
  Read(j["total"]["translation_mm"], &d->total_translation_mm);
  Read(j["total"]["rotation_deg"], &d->total_rotation_deg);
}

void Read(const JsonNode& j, SummaryPoint* p) {
  Read(j, &p->stats);
  Read(j["values"], &p->values);
  p->group = j["group"].String();
}

void Read(const JsonNode& j, DetectorSummary* d) {
  d->family = j["family"].String();
  if (j.Has("source")) d->source = j["source"].String();
  Read(j["overall"], &d->overall);
  Read(j["points"], &d->points);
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

nlohmann::json StatsToJson(const Stats& s) { return ToJson(s); }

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
  j["detectors"] = ToJson(s.detectors);
  if (s.error_budget) j["error_budget"] = ToJson(*s.error_budget);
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
  if (j.Has("overrides")) Read(j["overrides"], &s.overrides);
  s.frames = j["frames"].Integer();
  s.rows = j["rows"].Integer();
  Read(j["detectors"], &s.detectors);
  if (j.Has("error_budget")) {
    ErrorBudget budget;
    Read(j["error_budget"], &budget);
    s.error_budget = std::move(budget);
  }
  return s;
}

Summary LoadSummaryFile(const std::string& path) { return SummaryFromJson(LoadJsonFile(path), path); }

bool operator==(const Summary& a, const Summary& b) { return Eq(a, b); }

}  // namespace ringsim
