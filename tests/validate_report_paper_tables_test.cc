// The typed paper tables: the transcription loads, every malformed entry is one
// `file:key: problem` when the experiment loads, and the tables stay out of the fingerprint.
#include "validate/paper_tables.h"

#include <gtest/gtest.h>

#include <fstream>
#include <set>

#include "core/error.h"
#include "tests/test_util.h"
#include "validate/experiment.h"

namespace ringsim {
namespace {

TEST(PaperTables, TheTranscriptionLoadsTyped) {
  const PaperTables t = LoadPaperTables(testing::SourcePath("configs/experiments/paper_tables.yaml"));
  std::set<int> ids;
  for (const PaperTable& table : t.tables) ids.insert(table.id);
  EXPECT_EQ(ids, (std::set<int>{2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 13, 14}));
  const PaperTable* table2 = t.Find(2);
  ASSERT_NE(table2, nullptr);
  ASSERT_TRUE(table2->conditions.size_mm && table2->conditions.camera && table2->conditions.distance_m);
  EXPECT_EQ(*table2->conditions.size_mm, 67.5);
  EXPECT_EQ(*table2->conditions.camera, std::make_pair(2048, 2048));
  // A range is text, a figure a number; the select values are numbers.
  const PaperFigure& range = table2->rows.at(0).paper.at("ring");
  EXPECT_FALSE(range.IsNumber());
  EXPECT_EQ(range.text, "1.7–5.8");
  EXPECT_EQ(t.Find(3)->rows.at(0).paper.at("ring").number, 400);
  EXPECT_EQ(t.Find(5)->rows.at(2).select.at("yaw_deg"), 45);
  EXPECT_EQ(t.Find(9)->rows.at(0).experiment, "sec5_7_4_distances");
  EXPECT_EQ(t.Find(12), nullptr);
}

struct Malformed {
  std::string name, yaml, key;  // the key the error names, after "paper_tables.yaml:"
};

class PaperTablesMalformed : public ::testing::TestWithParam<Malformed> {};

TEST_P(PaperTablesMalformed, SaysFileKeyAndProblem) {
  const Malformed& m = GetParam();
  try {
    ParsePaperTables(ConfigNode::FromString(m.yaml, "paper_tables.yaml"));
    ADD_FAILURE() << "no error for " << m.yaml;
  } catch (const Error& e) {
    const std::string what = e.what();
    EXPECT_EQ(what.rfind("paper_tables.yaml:" + m.key + ": ", 0), 0u) << what;
    EXPECT_EQ(what.find('\n'), std::string::npos) << what;
  }
}

const std::string kRow = R"({label: a, metric: translation_mean_mm)";
INSTANTIATE_TEST_SUITE_P(
    Entries, PaperTablesMalformed,
    ::testing::Values(
        Malformed{"select_not_a_number", "tables: [{id: 2, title: t, rows: [" + kRow + ", select: {yaw_deg: zero}}]}]",
                  "tables[0].rows[0].select.yaw_deg"},
        Malformed{"unknown_metric", "tables: [{id: 2, title: t, rows: [{label: a, metric: accuracy}]}]",
                  "tables[0].rows[0].metric"},
        Malformed{"unknown_family", "tables: [{id: 2, title: t, rows: [" + kRow + ", paper: {qr: 1}}]}]",
                  "tables[0].rows[0].paper.qr"},
        Malformed{"figure_a_list", "tables: [{id: 2, title: t, rows: [" + kRow + ", paper: {ring: [1]}}]}]",
                  "tables[0].rows[0].paper.ring"},
        Malformed{"unknown_row_key", "tables: [{id: 2, title: t, rows: [" + kRow + ", selct: {}}]}]",
                  "tables[0].rows[0].selct"},
        Malformed{"id_twice", "tables: [{id: 2, title: t, rows: []}, {id: 2, title: u, rows: []}]", "tables[1].id"},
        Malformed{"id_not_whole", "tables: [{id: 2.5, title: t, rows: []}]", "tables[0].id"},
        Malformed{"camera_of_one", "tables: [{id: 2, title: t, rows: [], conditions: {camera: [2048]}}]",
                  "tables[0].conditions.camera"},
        Malformed{"distances_reversed", "tables: [{id: 2, title: t, rows: [], conditions: {distance_m: [6, 1]}}]",
                  "tables[0].conditions.distance_m"},
        Malformed{"no_rows", "tables: [{id: 2, title: t}]", "tables[0].rows"}),
    [](const ::testing::TestParamInfo<Malformed>& info) { return info.param.name; });

// An experiment in `dir` that names `tables`, with `paper_tables` beside it.
std::string WriteExperiment(const std::string& dir, const std::string& tables, const std::string& paper_tables) {
  const std::string path = dir + "/exp.yaml";
  std::ofstream(path) << "name: t\nscene: " << testing::SourcePath("configs/experiments/scenes/jhsm_640.yaml")
                      << "\npaper: {section: '5.2', tables: " << tables
                      << "}\nmarkers: [{family: ring, id: 0, size_mm: 90}]\ndetectors: [ring]\nsweep: {distance_m: [1]}\n";
  std::ofstream(dir + "/paper_tables.yaml") << paper_tables;
  return path;
}

TEST(PaperTables, LoadedWithTheExperiment) {
  const std::string dir = testing::MakeTempDir("paper_tables_ok");
  const Experiment e = LoadExperiment(WriteExperiment(
      dir, "[2]", "tables: [{id: 2, title: Two, rows: [{label: a, metric: time_s, paper: {ring: 0.077}}]}]"));
  EXPECT_EQ(e.paper_tables.numbers, std::vector<int>{2});
  ASSERT_NE(e.paper_tables.transcribed.Find(2), nullptr);
  EXPECT_EQ(e.paper_tables.transcribed.Find(2)->rows.at(0).paper.at("ring").number, 0.077);
}

TEST(PaperTables, AMalformedTableFailsTheExperimentsLoad) {
  const std::string dir = testing::MakeTempDir("paper_tables_bad");
  const std::string path =
      WriteExperiment(dir, "[2]", "tables: [{id: 2, title: Two, rows: [{label: a, metric: time_s, select: {x: y}}]}]");
  try {
    LoadExperiment(path);
    ADD_FAILURE() << "no error";
  } catch (const Error& e) {
    EXPECT_EQ(std::string(e.what()).rfind(dir + "/paper_tables.yaml:tables[0].rows[0].select.x: ", 0), 0u) << e.what();
  }
}

// The paper's figures change no frame: editing them keeps the sweep's fingerprint, so a
// finished folder resumes (and rewrites its report) instead of running again.
TEST(PaperTables, StayOutOfTheFingerprint) {
  const std::string dir = testing::MakeTempDir("paper_tables_fp");
  const std::string table = "tables: [{id: 2, title: Two, rows: [{label: a, metric: time_s, paper: {ring: ";
  const std::string path = WriteExperiment(dir, "[2]", table + "1}}]}]");
  const std::string before = LoadExperiment(path).fingerprint;
  WriteExperiment(dir, "[2]", table + "2}}]}]");
  const Experiment after = LoadExperiment(path);
  EXPECT_EQ(after.paper_tables.transcribed.Find(2)->rows.at(0).paper.at("ring").number, 2);
  EXPECT_EQ(after.fingerprint, before);
}

}  // namespace
}  // namespace ringsim
