// frames.csv rows (validate/frame_rows.cc), read on every resume and merge.
#include "fuzz/fuzz_util.h"
#include "validate/frame_rows.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string path = ringsim::fuzz::WriteScratch("frames.csv", data, size);
  ringsim::fuzz::ExpectOnlyErrors([&] {
    size_t tail = 0;
    std::vector<std::string> lines;
    const auto rows = ringsim::ReadFramesCsv(path, &tail, &lines);
    ringsim::WholeFrames(rows);
    for (const auto& r : rows) ringsim::ParseRowLine(ringsim::FormatRowLine(r), path, 1);
  });
  return 0;
}
