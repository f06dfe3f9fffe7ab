// ringsim: render fiducial markers with exact ground truth, detect them, measure poses.
// Thin by design: parse the command line, call a library, turn errors into one line.
#include <CLI/CLI.hpp>
#include <malloc.h>

#include <cstdio>
#include <exception>
#include <new>

#include "core/error.h"
#include "tools/commands.h"

int main(int argc, char** argv) {
  // A frame allocates and frees some twenty buffers of 4-32 MB (2048 x 2048 floats and
  // doubles). glibc's default maps each one afresh (its dynamic mmap threshold starts at
  // 128 kB) and the kernel zeroes every new page: on the 12-frame physical sweep
  // (bench/configs/physical_sweep_12.yaml) that was 592k page faults and a fifth of the CPU.
  // Served from the heap and kept there, later frames reuse the same pages: 173k faults, the
  // peak resident memory unchanged (~600 MB with two workers). 32 MB is glibc's largest
  // threshold; blocks above it are still mapped.
  mallopt(M_MMAP_THRESHOLD, 32 << 20);
  mallopt(M_TRIM_THRESHOLD, 1 << 30);
  CLI::App app{"ringsim: fiducial-marker simulator, detectors and validator"};
  app.require_subcommand(1);
  app.set_help_all_flag("--help-all", "Help for every subcommand");
  app.set_version_flag("--version", "ringsim " RINGSIM_VERSION);
  ringsim::tools::AddRenderCommand(app);
  ringsim::tools::AddMarkerCommand(app);
  ringsim::tools::AddDetectCommand(app);
  ringsim::tools::AddBenchCommand(app);
  ringsim::tools::AddArmCommand(app);
  ringsim::tools::AddSweepCommand(app);
  ringsim::tools::AddValidateCommand(app);
  ringsim::tools::AddGateCommand(app);
  ringsim::tools::AddMergeCommand(app);
  ringsim::tools::AddExportCommand(app);
  ringsim::tools::AddTable11Command(app);
  ringsim::tools::AddCameraCommand(app);
  ringsim::tools::AddTwinCommand(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  } catch (const ringsim::Error& e) {
    std::fprintf(stderr, "ringsim: error: %s\n", e.what());
    return 2;
  } catch (const std::bad_alloc&) {
    // An input that asks for more memory than there is: bad input, not a bug. The size
    // limits (docs/decisions.md) should refuse it earlier; this keeps the message one line.
    std::fprintf(stderr, "ringsim: error: out of memory (the input asks for more than this machine has)\n");
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "ringsim: internal error: %s\n", e.what());
    return 3;
  }
  return 0;
}
