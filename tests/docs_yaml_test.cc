// Every YAML example in the documentation (README.md, docs/*.md) is what ringsim reads: each
// ```yaml block parses, a block with `markers` and `camera` loads as a scene file, and a
// block with `lab:` loads as an experiment's lab section. A renamed key or a changed rule
// that leaves an example behind fails here.
#include <gtest/gtest.h>

#include <filesystem>
#include <string>
#include <vector>

#include "core/config.h"
#include "core/error.h"
#include "core/file_io.h"
#include "scene/lab.h"
#include "scene/scene.h"
#include "tests/test_util.h"

namespace ringsim {
namespace {

struct YamlExample {
  std::string file;
  int line = 0;  // of the opening fence
  std::string text;
};

std::vector<YamlExample> YamlExamples() {
  std::vector<std::string> files = {testing::SourcePath("README.md")};
  for (const auto& entry : std::filesystem::directory_iterator(testing::SourcePath("docs"))) {
    if (entry.path().extension() == ".md") files.push_back(entry.path().string());
  }
  std::vector<YamlExample> out;
  for (const std::string& file : files) {
    const std::string text = ReadFileBytes(file);
    int line = 1;
    bool in_block = false;
    YamlExample current;
    size_t pos = 0;
    while (pos < text.size()) {
      size_t end = text.find('\n', pos);
      if (end == std::string::npos) end = text.size();
      const std::string row = text.substr(pos, end - pos);
      if (!in_block && row.rfind("```yaml", 0) == 0) {
        in_block = true;
        current = {file, line, ""};
      } else if (in_block && row.rfind("```", 0) == 0) {
        in_block = false;
        out.push_back(current);
      } else if (in_block) {
        current.text += row + "\n";
      }
      pos = end + 1;
      ++line;
    }
  }
  return out;
}

TEST(DocsYaml, EveryExampleIsReadAsTheDocsSay) {
  const std::vector<YamlExample> examples = YamlExamples();
  ASSERT_GE(examples.size(), 2u) << "the design's scene example and lab.md's lab section";
  int scenes = 0, labs = 0;
  for (const YamlExample& example : examples) {
    const std::string where = example.file + ":" + std::to_string(example.line);
    SCOPED_TRACE(where);
    try {
      const ConfigNode root = ConfigNode::FromString(example.text, where);
      ASSERT_TRUE(root.IsMap()) << example.text;
      if (root.Has("markers") && root.Has("camera")) {
        const Scene scene = LoadScene(root, testing::SourcePath("configs/cameras"));
        EXPECT_FALSE(scene.markers.empty());
        ++scenes;
      }
      if (root.Has("lab")) {
        ParseLabSection(root.Child("lab"));
        ++labs;
      }
    } catch (const Error& e) {
      ADD_FAILURE() << where << ": " << e.what() << "\n" << example.text;
    }
  }
  EXPECT_GE(scenes, 1);
  EXPECT_GE(labs, 1);
}

}  // namespace
}  // namespace ringsim
