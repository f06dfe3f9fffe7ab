// Experiment YAML (validate/experiment.cc: sweeps, detectors, trajectories, arm targets).
#include "fuzz/fuzz_util.h"
#include "validate/experiment.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  // In experiments/ so that seeds' ../scenes/X.yaml and ../cameras resolve.
  const std::string path = ringsim::fuzz::WriteScratch("experiments/input.yaml", data, size);
  ringsim::fuzz::ExpectOnlyErrors([&] { ringsim::LoadExperiment(path); });
  return 0;
}
