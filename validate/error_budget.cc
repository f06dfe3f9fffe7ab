#include "validate/error_budget.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <set>

#include "core/error.h"
#include "core/rng.h"
#include "validate/metrics.h"

namespace ringsim {
namespace {

struct ConditionErrors {
  int truths = 0, detected = 0, posed = 0, flips = 0;
  std::vector<double> t_mm, r_deg;
  std::vector<std::pair<uint64_t, int>> frame;  // (frame seed, marker) of each error, for pairing
};

// The errors of `a` and `b` on their common frames, in one order, when every frame of each
// is in the other; empty otherwise (then the interval resamples the conditions apart).
std::vector<std::pair<size_t, size_t>> Pairs(const ConditionErrors& a, const ConditionErrors& b) {
  if (a.frame.size() != b.frame.size()) return {};
  std::map<std::pair<uint64_t, int>, size_t> index_b;
  for (size_t i = 0; i < b.frame.size(); ++i) index_b[b.frame[i]] = i;
  if (index_b.size() != b.frame.size()) return {};  // a frame twice: not one frame per key
  std::vector<std::pair<size_t, size_t>> pairs;
  for (size_t i = 0; i < a.frame.size(); ++i) {
    const auto it = index_b.find(a.frame[i]);
    if (it == index_b.end()) return {};
    pairs.emplace_back(i, it->second);
  }
  return pairs;
}

// alone's interval for one error kind: paired over `pairs` when there are any.
void AloneInterval(const std::vector<double>& only, const std::vector<double>& ideal,
                   const std::vector<std::pair<size_t, size_t>>& pairs, uint64_t seed, ErrorBudgetShare* out) {
  BootstrapOptions options;
  options.seed = seed;
  DifferenceInterval ci;
  if (!pairs.empty()) {
    std::vector<double> a, b;
    for (const auto& [i, j] : pairs) {
      a.push_back(only[i]);
      b.push_back(ideal[j]);
    }
    ci = BootstrapMeanDifference(a, b, /*paired=*/true, options);
  } else {
    ci = BootstrapMeanDifference(only, ideal, /*paired=*/false, options);
  }
  out->alone_lo = ci.lo;
  out->alone_hi = ci.hi;
  out->alone_pairs = static_cast<int>(pairs.size());
}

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

DifferenceInterval BootstrapMeanDifference(const std::vector<double>& a, const std::vector<double>& b, bool paired,
                                          const BootstrapOptions& options) {
  RINGSIM_CHECK(!paired || a.size() == b.size());
  if (a.size() < 2 || b.size() < 2) return {};
  Rng rng(options.seed);
  auto draw_mean = [&rng](const std::vector<double>& v) {
    double sum = 0;
    for (size_t k = 0; k < v.size(); ++k) sum += v[rng.UniformInt(0, static_cast<int>(v.size()) - 1)];
    return sum / static_cast<double>(v.size());
  };
  std::vector<double> differences;
  if (paired) {
    for (size_t i = 0; i < a.size(); ++i) differences.push_back(a[i] - b[i]);
  }
  std::vector<double> stats(static_cast<size_t>(options.resamples));
  for (double& stat : stats) stat = paired ? draw_mean(differences) : draw_mean(a) - draw_mean(b);
  std::sort(stats.begin(), stats.end());
  // Percentiles by linear interpolation between order statistics.
  auto quantile = [&stats](double q) {
    const double at = q * static_cast<double>(stats.size() - 1);
    const size_t i = static_cast<size_t>(std::floor(at));
    const size_t j = std::min(i + 1, stats.size() - 1);
    return stats[i] + (at - static_cast<double>(i)) * (stats[j] - stats[i]);
  };
  const double tail = (1 - options.level) / 2;
  return {quantile(tail), quantile(1 - tail)};
}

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
    c.frame.emplace_back(r.seed, r.marker);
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
      // Seeded per source and kind, so the same rows give the same intervals.
      const auto pairs = Pairs(only, ideal);
      const uint64_t seed = DeriveSeed(1, 2 * d.sources.size());
      AloneInterval(only.t_mm, ideal.t_mm, pairs, seed, &entry.translation_mm);
      AloneInterval(only.r_deg, ideal.r_deg, pairs, seed + 1, &entry.rotation_deg);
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
