// A sweep folder's own files as merge and resume read them back (validate/sweep_runner.cc's
// ReadSweepManifest, validate/summary.cc's LoadSummaryFile). The first byte picks: 0
// sweep.json, 1 summary.json.
#include "fuzz/fuzz_util.h"
#include "validate/summary.h"
#include "validate/sweep_runner.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size < 1) return 0;
  const bool summary = data[0] & 1;
  const std::string path = ringsim::fuzz::WriteScratch(summary ? "summary.json" : "sweep.json", data + 1, size - 1);
  ringsim::fuzz::ExpectOnlyErrors([&] {
    if (summary) {
      ringsim::LoadSummaryFile(path);
    } else {
      ringsim::ReadSweepManifest(path);
    }
  });
  return 0;
}
