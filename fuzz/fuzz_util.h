// Shared by the libFuzzer harnesses (fuzz/README.md). A harness calls one parser or
// detector on the fuzzer's bytes; ringsim::Error is the expected answer to bad input and is
// swallowed, any other exception is a defect (the command line would exit with rc 3) and
// aborts, so libFuzzer reports it with its input.
#pragma once

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <new>
#include <string>

#include "core/error.h"

namespace ringsim::fuzz {

// A folder of this process's own under /tmp for the files a harness must write (parsers that
// take a path). It holds experiments/ and scene_in/ and links cameras, scenes, detectors, arms and
// trajectories to configs/, so seeds' relative references resolve.
const std::string& ScratchDir();

// Writes `bytes` to ScratchDir()/`name` and returns the path.
std::string WriteScratch(const std::string& name, const uint8_t* data, size_t size);

// The repository's folder (RINGSIM_SOURCE_DIR at build time).
std::string SourceDir();

// Runs f(); ringsim::Error returns normally, anything else (bad_alloc included: the limits
// should refuse such an input first) aborts with its message.
template <typename F>
void ExpectOnlyErrors(F&& f) {
  try {
    f();
  } catch (const ringsim::Error& e) {
    // RINGSIM_FUZZ_VERBOSE=1 shows which seeds parse and which are refused, and why.
    static const bool verbose = std::getenv("RINGSIM_FUZZ_VERBOSE") != nullptr;
    if (verbose) std::fprintf(stderr, "fuzz: %s\n", e.what());
  } catch (const std::exception& e) {
    std::fprintf(stderr, "fuzz: not a ringsim::Error: %s\n", e.what());
    std::abort();
  }
}

}  // namespace ringsim::fuzz
