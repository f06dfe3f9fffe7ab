// The accuracy CI (ctest label `accuracy`): a small seeded sweep whose summary must stay within
// the floors of tests/accuracy_floors.yaml, per detector.
#include <gtest/gtest.h>

#include <cmath>

#include "core/config.h"
#include "core/json_io.h"
#include "tests/test_util.h"
#include "validate/experiment.h"
#include "validate/pipeline.h"

namespace ringsim {
namespace {

double PointValue(const nlohmann::json& point, const char* a, const char* b) {
  const auto& v = point[a][b];
  return v.is_number() ? v.get<double>() : NAN;
}

TEST(Accuracy, SweepStaysWithinFloors) {
  const ConfigNode floors = ConfigNode::LoadFile(testing::SourcePath("tests/accuracy_floors.yaml"));
  floors.CheckKeys({"experiment", "floors"});
  const Experiment e = LoadExperiment(testing::SourcePath(floors.String("experiment")));
  const std::string out = testing::MakeTempDir("accuracy");
  PipelineOptions options;
  options.threads = 2;
  options.progress = ProgressMode::kNone;
  RunExperiment(e, out, options);
  const nlohmann::json summary = LoadJsonFile(SummaryPath(out));
  int checked = 0;
  for (const ConfigNode& f : floors.Child("floors").Elements()) {
    f.CheckKeys({"detector", "metric", "distance_m", "from_m", "to_m", "max", "min"});
    const std::string detector = f.String("detector");
    const std::string metric = f.String("metric");
    ASSERT_TRUE(summary["detectors"].contains(detector)) << detector << " missing from the summary";
    const nlohmann::json& d = summary["detectors"][detector];
    double value = NAN;
    if (metric == "translation_mean_mm" || metric == "rotation_mean_deg") {
      const double distance = f.Number("distance_m");
      for (const auto& p : d["points"]) {
        if (std::abs(p["values"].value("distance_m", -1.0) - distance) < 1e-9) {
          value = PointValue(p, metric == "translation_mean_mm" ? "translation_mm" : "rotation_deg", "mean");
        }
      }
    } else if (metric == "keypoint_mean_px") {
      value = PointValue(d["overall"], "keypoint_px", "mean");
    } else if (metric == "false_positives") {
      value = d["overall"].value("false_positives", -1.0);
    } else if (metric == "detection_rate") {
      const double lo = f.Number("from_m"), hi = f.Number("to_m");
      int truths = 0, detected = 0;
      for (const auto& p : d["points"]) {
        const double distance = p["values"].value("distance_m", -1.0);
        if (distance >= lo && distance <= hi) {
          truths += p.value("truths", 0);
          detected += p.value("detected", 0);
        }
      }
      ASSERT_GT(truths, 0) << f.key_path() << ": no sweep point in range";
      value = static_cast<double>(detected) / truths;
    } else {
      FAIL() << f.file() << ":" << f.key_path() << ": unknown metric " << metric;
    }
    ASSERT_TRUE(std::isfinite(value)) << detector << " " << metric << ": no value (nothing detected?)";
    if (f.Has("max")) {
      EXPECT_LE(value, f.Number("max")) << detector << " " << metric << " above its floor";
    }
    if (f.Has("min")) {
      EXPECT_GE(value, f.Number("min")) << detector << " " << metric << " below its floor";
    }
    ++checked;
  }
  EXPECT_GT(checked, 0);
}

}  // namespace
}  // namespace ringsim
