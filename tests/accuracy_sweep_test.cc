// The accuracy CI (ctest label `accuracy`): a small seeded sweep whose summary must stay within
// the floors of tests/accuracy_floors.yaml, per detector. The floors go through the code of
// `ringsim gate` (validate/gate.h), so this test and a user's CI give the same verdicts.
#include <gtest/gtest.h>

#include "tests/test_util.h"
#include "validate/experiment.h"
#include "validate/gate.h"
#include "validate/pipeline.h"

namespace ringsim {
namespace {

TEST(Accuracy, SweepStaysWithinFloors) {
  const GateFile floors = LoadGateFile(testing::SourcePath("tests/accuracy_floors.yaml"));
  ASSERT_FALSE(floors.experiment.empty()) << "accuracy_floors.yaml names no experiment";
  const Experiment e = LoadExperiment(testing::SourcePath(floors.experiment));
  const std::string out = testing::MakeTempDir("accuracy");
  PipelineOptions options;
  options.threads = 2;
  options.progress = ProgressMode::kNone;
  RunExperiment(e, out, options);
  const std::vector<FloorVerdict> verdicts = EvaluateGate(LoadSummaryFile(SummaryPath(out)), floors.floors);
  ASSERT_EQ(verdicts.size(), floors.floors.size());
  for (const FloorVerdict& v : verdicts) {
    EXPECT_TRUE(v.holds) << v.floor.where << ": " << v.floor.detector << " " << v.floor.metric << " at "
                         << v.point << " = " << v.measured << " " << v.note;
  }
  std::printf("%s", GateTable(verdicts).c_str());
}

}  // namespace
}  // namespace ringsim
