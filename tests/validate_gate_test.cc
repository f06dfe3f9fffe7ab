// `ringsim gate` (validate/gate.h): floors against a summary built from seeded rows whose
// errors are known, so each measured value is checked against an independent computation; a
// seeded regression fails the gate, and its JUnit XML parses with Python's xml.etree.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <random>

#include "core/error.h"
#include "core/file_io.h"
#include "tests/test_util.h"
#include "validate/gate.h"
#include "validate/summary.h"

namespace ringsim {
namespace {

constexpr int kFramesPerPoint = 20;
const double kDistancesM[] = {1.0, 2.0, 3.0};

struct Synthetic {
  std::vector<FrameRow> rows;
  std::map<double, std::vector<double>> translation_mm;  // by distance, the posed rows' errors
  std::map<double, std::pair<int, int>> detected;        // by distance: (detected, truths)
};

// Rows of one detector "mine" at three distances; translation errors |N(0, sigma)| along z,
// sigma scaled by `regression` at 2 m; one frame in five a miss.
Synthetic SyntheticRun(uint64_t seed, double sigma_mm, double regression_at_2m) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> noise(0, 1);
  Synthetic s;
  int64_t frame = 0;
  for (int p = 0; p < 3; ++p) {
    const double d = kDistancesM[p];
    for (int k = 0; k < kFramesPerPoint; ++k, ++frame) {
      FrameRow r;
      r.frame = frame;
      r.detector = "mine";
      r.family = "aruco";
      r.marker = 0;
      r.id = 3;
      r.sweep.point = p;
      r.sweep.distance_m = d;
      r.truth.translation = Eigen::Vector3d(0, 0, d);
      r.time_ms = 1;
      const bool hit = (rng() % 5) != 0;
      s.detected[d].second += 1;
      if (hit) {
        s.detected[d].first += 1;
        const double err = noise(rng) * sigma_mm * (d == 2.0 ? regression_at_2m : 1);
        r.detected = r.has_pose = true;
        r.decoded_id = 3;
        r.estimate.translation = Eigen::Vector3d(0, 0, d + err * 1e-3);
        r.error = ComputePoseError(r.estimate, r.truth);
        r.keypoint_error_px = 0.05;
        s.translation_mm[d].push_back(std::abs(err));
      }
      s.rows.push_back(r);
    }
  }
  return s;
}

double Mean(const std::vector<double>& v) {
  double sum = 0;
  for (double x : v) sum += x;
  return sum / static_cast<double>(v.size());
}

std::vector<Floor> Floors(const std::string& yaml) {
  const std::string dir = testing::MakeTempDir("gate_floors");
  WriteFileAtomic(dir + "/floors.yaml", yaml);
  return LoadGateFile(dir + "/floors.yaml").floors;
}

const char* kFloors =
    "floors:\n"
    "  - {detector: mine, metric: translation_mean_mm, distance_m: 2.0, max: 1.0}\n"
    "  - {detector: mine, metric: translation_mean_mm, max: 1.0}\n"
    "  - {detector: mine, metric: detection_rate, from_m: 1.5, to_m: 3.5, min: 0.5}\n"
    "  - {detector: mine, metric: keypoint_mean_px, max: 0.1}\n"
    "  - {detector: mine, metric: false_positives, max: 0}\n";

TEST(Gate, MeasuresWhatTheRowsSayAndPasses) {
  for (uint64_t seed = 1; seed <= 5; ++seed) {
    const Synthetic s = SyntheticRun(seed, /*sigma_mm=*/0.2, /*regression_at_2m=*/1);
    const Summary summary = ComputeSummary(s.rows, SummaryInfo{"t", "", seed, 60, {}});
    const std::vector<FloorVerdict> v = EvaluateGate(summary, Floors(kFloors));
    ASSERT_EQ(v.size(), 5u);
    EXPECT_NEAR(v[0].measured, Mean(s.translation_mm.at(2.0)), 1e-9);
    std::vector<double> all;
    for (const auto& [d, e] : s.translation_mm) all.insert(all.end(), e.begin(), e.end());
    EXPECT_NEAR(v[1].measured, Mean(all), 1e-9);
    const double rate = static_cast<double>(s.detected.at(2.0).first + s.detected.at(3.0).first) /
                        (s.detected.at(2.0).second + s.detected.at(3.0).second);
    EXPECT_NEAR(v[2].measured, rate, 1e-12);
    EXPECT_NEAR(v[3].measured, 0.05, 1e-12);
    EXPECT_EQ(v[4].measured, 0);
    for (const auto& f : v) EXPECT_TRUE(f.holds) << seed << " " << f.floor.metric << " " << f.measured;
  }
}

// `at:` picks points by any sweep axis; at: {distance_m: D} is distance_m: D.
TEST(Gate, AtPicksPointsByTheirSweepValues) {
  const Synthetic s = SyntheticRun(2, 0.2, 1);
  const Summary summary = ComputeSummary(s.rows, SummaryInfo{"t", "", 2, 60, {}});
  const std::vector<FloorVerdict> v = EvaluateGate(
      summary, Floors("floors:\n"
                      "  - {detector: mine, metric: translation_mean_mm, at: {distance_m: 3.0}, max: 1}\n"
                      "  - {detector: mine, metric: translation_mean_mm, distance_m: 3.0, max: 1}\n"
                      "  - {detector: mine, metric: translation_mean_mm, at: {yaw_deg: 30}, max: 1}\n"));
  EXPECT_NEAR(v[0].measured, Mean(s.translation_mm.at(3.0)), 1e-9);
  EXPECT_EQ(v[0].point, v[1].point);
  EXPECT_EQ(v[0].measured, v[1].measured);
  EXPECT_FALSE(v[2].holds);  // not swept over yaw: no such point
  EXPECT_NE(v[2].note.find("no sweep point"), std::string::npos);
}

TEST(Gate, SeededRegressionFailsOnlyItsFloors) {
  for (uint64_t seed = 1; seed <= 5; ++seed) {
    // Ten times the error at 2 m: its mean (about 1.6 mm for sigma 0.2 mm) breaks the 1 mm
    // floor at 2 m; the keypoints, the rate and the false positives are untouched.
    const Synthetic s = SyntheticRun(seed, /*sigma_mm=*/0.2, /*regression_at_2m=*/10);
    const std::vector<FloorVerdict> v =
        EvaluateGate(ComputeSummary(s.rows, SummaryInfo{"t", "", seed, 60, {}}), Floors(kFloors));
    EXPECT_FALSE(v[0].holds) << seed << " measured " << v[0].measured;
    EXPECT_TRUE(v[2].holds);
    EXPECT_TRUE(v[3].holds);
    EXPECT_TRUE(v[4].holds);
  }
}

TEST(Gate, WhatWasNotMeasuredDoesNotHold) {
  Synthetic s = SyntheticRun(1, 0.2, 1);
  // A detector that finds nothing: no pose to measure.
  for (size_t i = 0, n = s.rows.size(); i < n; ++i) {
    FrameRow blind = s.rows[i];
    blind.detector = "blind";
    blind.detected = blind.has_pose = false;
    blind.error = PoseError();
    blind.keypoint_error_px = NAN;
    s.rows.push_back(blind);
  }
  const Summary summary = ComputeSummary(s.rows, SummaryInfo{"t", "", 1, 60, {}});
  const std::vector<FloorVerdict> v = EvaluateGate(
      summary, Floors("floors:\n"
                      "  - {detector: theirs, metric: translation_mean_mm, max: 10}\n"
                      "  - {detector: mine, metric: translation_mean_mm, distance_m: 7, max: 10}\n"
                      "  - {detector: blind, metric: rotation_mean_deg, distance_m: 1, max: 10}\n"));
  for (const auto& f : v) {
    EXPECT_FALSE(f.holds) << f.floor.where;
    EXPECT_FALSE(f.note.empty()) << f.floor.where;
  }
  EXPECT_NE(v[0].note.find("not in the summary"), std::string::npos);
  EXPECT_NE(v[1].note.find("no sweep point"), std::string::npos);
}

TEST(Gate, BadFloorsNameTheKey) {
  const std::string dir = testing::MakeTempDir("gate_bad");
  auto error_of = [&](const std::string& yaml) {
    WriteFileAtomic(dir + "/f.yaml", yaml);
    return testing::ErrorOf([&] { LoadGateFile(dir + "/f.yaml"); });
  };
  EXPECT_NE(error_of("floors:\n  - {detector: a, metric: speed, max: 1}\n").find("floors[0].metric"),
            std::string::npos);
  EXPECT_NE(error_of("floors:\n  - {detector: a, metric: wrong_ids}\n").find("needs max or min"),
            std::string::npos);
  EXPECT_NE(error_of("floors:\n  - {detector: a, metric: wrong_ids, max: 1, maxx: 2}\n").find("maxx"),
            std::string::npos);
  EXPECT_NE(error_of("floors:\n  - {detector: a, metric: detection_rate, from_m: 1, min: 1}\n").find("to_m"),
            std::string::npos);
  EXPECT_NE(error_of("floors: []\n").find("no floors"), std::string::npos);
  EXPECT_NE(error_of("floors:\n  - {detector: a, metric: wrong_ids, at: {yaw: 1}, max: 1}\n").find("floors[0].at.yaw"),
            std::string::npos);
  EXPECT_NE(error_of("flors: []\n").find("flors"), std::string::npos);
}

// The command: exit 0 / 1 / 2, one line per floor, JUnit XML that xml.etree reads with one
// testcase per floor and a failure element on each failed floor.
TEST(Gate, CommandExitsAndWritesJUnit) {
  const std::string dir = testing::MakeTempDir("gate_cli");
  WriteFileAtomic(dir + "/floors.yaml", kFloors);
  for (double regression : {1.0, 10.0}) {
    const Synthetic s = SyntheticRun(3, 0.2, regression);
    WriteFileAtomic(dir + "/summary.json", SummaryJsonText(ComputeSummary(s.rows, SummaryInfo{"t", "", 3, 60, {}})));
    const std::string xml = dir + "/gate.xml";
    const auto r = testing::RunRingsim("gate --summary " + dir + "/summary.json --floors " + dir +
                                       "/floors.yaml --junit " + xml);
    const bool regressed = regression > 1;
    EXPECT_EQ(r.exit_code, regressed ? 1 : 0) << r.out << r.err;
    int lines = 0;
    for (char c : r.out) lines += c == '\n';
    EXPECT_EQ(lines, 6) << r.out;  // a header and five floors
    EXPECT_NE(r.out.find(regressed ? "FAIL" : "pass"), std::string::npos) << r.out;
    const std::string check = dir + "/check.txt";
    const std::string py =
        "import sys, xml.etree.ElementTree as ET\n"
        "root = ET.parse(sys.argv[1]).getroot()\n"
        "cases = root.findall('./testsuite/testcase')\n"
        "print(len(cases), sum(1 for c in cases if c.find('failure') is not None), root.get('failures'))\n";
    WriteFileAtomic(dir + "/check.py", py);
    ASSERT_EQ(std::system(("python3 " + dir + "/check.py " + xml + " > " + check).c_str()), 0);
    EXPECT_EQ(ReadFileBytes(check), regressed ? "5 1 1\n" : "5 0 0\n");
  }
  auto r = testing::RunRingsim("gate --summary " + dir + "/none.json --floors " + dir + "/floors.yaml");
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("none.json"), std::string::npos) << r.err;
  WriteFileAtomic(dir + "/bad.yaml", "floors:\n  - {detector: mine, metric: nope, max: 1}\n");
  r = testing::RunRingsim("gate --summary " + dir + "/summary.json --floors " + dir + "/bad.yaml --junit " + dir +
                          "/bad.xml");
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_FALSE(FileExists(dir + "/bad.xml"));
}

}  // namespace
}  // namespace ringsim
