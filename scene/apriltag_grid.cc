// libapriltag adapter: the only file that includes libapriltag in scene/.
//
// The module grid is exactly what libapriltag's apriltag_to_image() draws (3.3): a
// total_width x total_width grid, black everywhere except a one-module white square ring of
// side width_at_border + 2 (or width_at_border when reversed_border), and the data bits that
// are 1, at (bit_x, bit_y) relative to the detection square's top-left module, most
// significant bit first. Bits of tagStandard* / tagCircle* lie outside the detection square,
// so their coordinates are negative (stored as uint32_t; read back as int32_t).
#include <apriltag/apriltag.h>
#include <apriltag/tag16h5.h>
#include <apriltag/tag25h9.h>
#include <apriltag/tag36h10.h>
#include <apriltag/tag36h11.h>
#include <apriltag/tagCircle21h7.h>
#include <apriltag/tagCircle49h12.h>
#include <apriltag/tagCustom48h12.h>
#include <apriltag/tagStandard41h12.h>
#include <apriltag/tagStandard52h13.h>

#include <memory>

#include "core/error.h"
#include "core/tag_families.h"
#include "scene/module_grid.h"

namespace ringsim {
namespace {

struct FamilyEntry {
  const char* name;
  apriltag_family_t* (*create)();
  void (*destroy)(apriltag_family_t*);
};

const FamilyEntry kFamilies[] = {
#define RINGSIM_FAMILY_ENTRY(name) {#name, name##_create, name##_destroy},
    RINGSIM_APRILTAG_FAMILIES(RINGSIM_FAMILY_ENTRY)
#undef RINGSIM_FAMILY_ENTRY
};

using FamilyPtr = std::unique_ptr<apriltag_family_t, void (*)(apriltag_family_t*)>;

FamilyPtr OpenFamily(const std::string& name, const std::string& file,
                     const std::string& key_prefix) {
  for (const FamilyEntry& entry : kFamilies) {
    if (name == entry.name) return FamilyPtr(entry.create(), entry.destroy);
  }
  std::string list;
  for (const FamilyEntry& entry : kFamilies)
    list += (list.empty() ? "" : ", ") + std::string(entry.name);
  throw Error(file, MarkerKeyName(key_prefix, "tag_family"),
              "unknown AprilTag family '" + name + "' (expected one of: " + list + ")");
}

}  // namespace

const std::vector<std::string>& AprilTagFamilyNames() {
  static const std::vector<std::string> kNames = [] {
    std::vector<std::string> names;
    for (const FamilyEntry& entry : kFamilies) names.push_back(entry.name);
    return names;
  }();
  return kNames;
}

int AprilTagCodeCount(const std::string& tag_family, const std::string& file,
                      const std::string& key_prefix) {
  return static_cast<int>(OpenFamily(tag_family, file, key_prefix)->ncodes);
}

ModuleGrid MakeAprilTagGrid(const std::string& tag_family, int id, const std::string& file,
                            const std::string& key_prefix) {
  const FamilyPtr family = OpenFamily(tag_family, file, key_prefix);
  const int count = static_cast<int>(family->ncodes);
  if (id < 0 || id >= count) {
    throw Error(file, MarkerKeyName(key_prefix, "id"),
                "id " + std::to_string(id) + " is out of range for " + tag_family + " (0.." +
                    std::to_string(count - 1) + ")");
  }
  const int total = family->total_width;
  const int at_border = family->width_at_border;
  RINGSIM_CHECK_EQ((total - at_border) % 2, 0);

  ModuleGrid grid;
  grid.width = total;
  grid.border_width = at_border;
  grid.ink.assign(static_cast<size_t>(total) * total, 1);
  auto set_white = [&](int row, int col) {
    RINGSIM_CHECK(row >= 0 && row < total && col >= 0 && col < total);
    grid.ink[static_cast<size_t>(row) * total + col] = 0;
  };

  // The white ring, as apriltag_to_image() draws it.
  const int white_width = at_border + (family->reversed_border ? 0 : 2);
  const int white_start = (total - white_width) / 2;
  for (int i = 0; i < white_width; ++i) {
    set_white(white_start, white_start + i);
    set_white(white_start + white_width - 1, white_start + i);
    set_white(white_start + i, white_start);
    set_white(white_start + i, white_start + white_width - 1);
  }
  const int border_start = (total - at_border) / 2;
  const uint64_t code = family->codes[id];
  const int nbits = static_cast<int>(family->nbits);
  for (int i = 0; i < nbits; ++i) {
    if (code & (uint64_t{1} << (nbits - i - 1))) {
      set_white(static_cast<int32_t>(family->bit_y[i]) + border_start,
                static_cast<int32_t>(family->bit_x[i]) + border_start);
    }
  }

  // Classic families keep a white outer ring inside the grid; families with data outside
  // the detection square (reversed border) may ink the outermost ring.
  SetQuietZone(/*min_white_modules=*/2, &grid);
  return grid;
}

}  // namespace ringsim
