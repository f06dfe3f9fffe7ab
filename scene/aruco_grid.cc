// OpenCV ArUco adapter: the only file in scene/ that includes OpenCV.
//
// Bits come from cv::aruco::Dictionary::getBitsFromByteList (rotation 0, the way drawMarker
// draws the marker: row 0 at the top, 1 = white), framed by a one-module black border.
#include <opencv2/aruco/dictionary.hpp>
#include <opencv2/core.hpp>

#include "core/error.h"
#include "core/tag_families.h"
#include "scene/module_grid.h"

namespace ringsim {
namespace {

struct DictionaryEntry {
  const char* name;
  cv::aruco::PREDEFINED_DICTIONARY_NAME value;
};

#define RINGSIM_DICT_ENTRY(name) {#name, cv::aruco::name},
const DictionaryEntry kDictionaries[] = {RINGSIM_ARUCO_DICTIONARIES(RINGSIM_DICT_ENTRY)};
#undef RINGSIM_DICT_ENTRY

cv::Ptr<cv::aruco::Dictionary> OpenDictionary(const std::string& name, const std::string& file,
                                              const std::string& key_prefix) {
  for (const DictionaryEntry& entry : kDictionaries) {
    if (name == entry.name) return cv::aruco::getPredefinedDictionary(entry.value);
  }
  std::string list;
  for (const DictionaryEntry& entry : kDictionaries) {
    list += (list.empty() ? "" : ", ") + std::string(entry.name);
  }
  throw Error(file, MarkerKeyName(key_prefix, "dictionary"),
              "unknown ArUco dictionary '" + name + "' (expected one of: " + list + ")");
}

}  // namespace

const std::vector<std::string>& ArucoDictionaryNames() {
  static const std::vector<std::string> kNames = [] {
    std::vector<std::string> names;
    for (const DictionaryEntry& entry : kDictionaries) names.push_back(entry.name);
    return names;
  }();
  return kNames;
}

int ArucoCodeCount(const std::string& dictionary, const std::string& file,
                   const std::string& key_prefix) {
  return OpenDictionary(dictionary, file, key_prefix)->bytesList.rows;
}

ModuleGrid MakeArucoGrid(const std::string& dictionary, int id, const std::string& file,
                         const std::string& key_prefix) {
  const cv::Ptr<cv::aruco::Dictionary> dict = OpenDictionary(dictionary, file, key_prefix);
  const int count = dict->bytesList.rows;
  if (id < 0 || id >= count) {
    throw Error(file, MarkerKeyName(key_prefix, "id"),
                "id " + std::to_string(id) + " is out of range for " + dictionary + " (0.." +
                    std::to_string(count - 1) + ")");
  }
  const int bits_per_side = dict->markerSize;
  const cv::Mat bits = cv::aruco::Dictionary::getBitsFromByteList(
      dict->bytesList.rowRange(id, id + 1), bits_per_side);
  RINGSIM_CHECK_EQ(bits.rows, bits_per_side);
  RINGSIM_CHECK_EQ(bits.cols, bits_per_side);

  ModuleGrid grid;
  grid.width = bits_per_side + 2;  // one-module black border each side
  grid.border_width = grid.width;
  grid.ink.assign(static_cast<size_t>(grid.width) * grid.width, 1);
  for (int row = 0; row < bits_per_side; ++row) {
    for (int col = 0; col < bits_per_side; ++col) {
      if (bits.at<uint8_t>(row, col) != 0) {
        grid.ink[static_cast<size_t>(row + 1) * grid.width + (col + 1)] = 0;
      }
    }
  }
  SetQuietZone(/*min_white_modules=*/2, &grid);
  return grid;
}

}  // namespace ringsim
