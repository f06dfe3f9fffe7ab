#include "validate/error_budget.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <set>

#include "validate/metrics.h"

namespace ringsim {
namespace {

struct ConditionErrors {
  int truths = 0, detected = 0, posed = 0, flips = 0;
  std::vector<double> t_mm, r_deg;
};

double Mean(const std::vector<double>& v) { return v.empty() ? NAN : ComputeStats(v).mean; }
double Rms(const std::vector<double>& v) { return v.empty() ? NAN : ComputeStats(v).rms; }

ErrorBudgetMeanRms MeanRms(const std::vector<double>& v) { return {Mean(v), Rms(v)}; }

// alone, marginal and share of one source for one error kind.
ErrorBudgetShare SourceShare(const std::vector<double>& ideal, const std::vector<double>& lab,
                             const std::vector<double>& only, const std::vector<double>& without) {
  const double excess = Rms(lab) * Rms(lab) - Rms(ideal) * Rms(ideal);
  ErrorBudgetShare out;
  out.only_mean = Mean(only);
  out.without_mean = Mean(without);
  out.alone = Mean(only) - Mean(ideal);
  out.marginal = Mean(lab) - Mean(without);
  out.share = excess > 0 ? (Rms(only) * Rms(only) - Rms(ideal) * Rms(ideal)) / excess : NAN;
  return out;
}

}  // namespace

std::string BudgetCondition(const std::string& group) {
  const std::string prefix = "budget=";
  if (group.compare(0, prefix.size(), prefix) != 0) return "";
  const size_t slash = group.find('/', prefix.size());
  return group.substr(prefix.size(), slash == std::string::npos ? std::string::npos : slash - prefix.size());
}

std::optional<ErrorBudget> ComputeErrorBudget(const std::vector<FrameRow>& rows) {
  // detector -> condition -> errors; sources in the order their only_ conditions first appear.
  std::map<std::string, std::map<std::string, ConditionErrors>> by;
  std::vector<std::string> sources;
  bool against_arm = false;
  for (const FrameRow& r : rows) {
    const std::string condition = BudgetCondition(r.group);
    if (condition.empty()) continue;
    if (condition.compare(0, 5, "only_") == 0) {
      const std::string source = condition.substr(5);
      if (std::find(sources.begin(), sources.end(), source) == sources.end()) sources.push_back(source);
    }
    ConditionErrors& c = by[r.detector][condition];
    if (r.marker < 0) continue;
    ++c.truths;
    c.detected += r.detected;
    if (!r.has_pose) continue;
    ++c.posed;
    if (r.flip) {
      ++c.flips;
      continue;
    }
    const PoseError e = r.has_arm ? ComputePoseError(r.estimate, r.arm) : r.error;
    against_arm |= r.has_arm;
    c.t_mm.push_back(e.translation_norm_mm);
    c.r_deg.push_back(e.rotation_geodesic_deg);
  }
  if (by.empty()) return std::nullopt;
  ErrorBudget budget;
  budget.reference = against_arm ? "arm" : "truth";
  budget.sources = sources;
  for (auto& detector_entry : by) {
    std::map<std::string, ConditionErrors>& conditions = detector_entry.second;
    ErrorBudgetDetector& d = budget.detectors[detector_entry.first];
    // Only the conditions the rows hold (the look-ups below add empty ones).
    for (const auto& entry : conditions) {
      const ConditionErrors& c = entry.second;
      ErrorBudgetCondition& out = d.conditions[entry.first];
      out.truths = c.truths;
      out.detected = c.detected;
      out.detection_rate = c.truths ? static_cast<double>(c.detected) / c.truths : NAN;
      out.posed = c.posed;
      out.flips = c.flips;
      out.translation_mm = MeanRms(c.t_mm);
      out.rotation_deg = MeanRms(c.r_deg);
    }
    const ConditionErrors& ideal = conditions["ideal"];
    const ConditionErrors& lab = conditions["lab"];
    double t_share = 0, r_share = 0;
    for (const std::string& s : sources) {
      const ConditionErrors& only = conditions["only_" + s];
      // With one source, "without" it is the ideal lab.
      const ConditionErrors& without = conditions.count("without_" + s) ? conditions["without_" + s] : ideal;
      ErrorBudgetSource entry{s, SourceShare(ideal.t_mm, lab.t_mm, only.t_mm, without.t_mm),
                              SourceShare(ideal.r_deg, lab.r_deg, only.r_deg, without.r_deg)};
      if (std::isfinite(entry.translation_mm.share)) t_share += entry.translation_mm.share;
      if (std::isfinite(entry.rotation_deg.share)) r_share += entry.rotation_deg.share;
      d.sources.push_back(entry);
    }
    d.total_translation_mm = {Mean(ideal.t_mm), Mean(lab.t_mm), Mean(lab.t_mm) - Mean(ideal.t_mm), 1 - t_share};
    d.total_rotation_deg = {Mean(ideal.r_deg), Mean(lab.r_deg), Mean(lab.r_deg) - Mean(ideal.r_deg), 1 - r_share};
  }
  return budget;
}

}  // namespace ringsim
