// `ringsim gate --summary OUT/summary.json --floors FLOORS.yaml [--junit FILE.xml]`: checks a
// run's figures against floors (validate/gate.h). One line per floor on stdout; exit 0 when
// every floor holds, 1 when one does not, 2 on bad input (a missing or malformed file).
#include <cstdio>
#include <memory>
#include <string>

#include "core/file_io.h"
#include "tools/commands.h"
#include "validate/gate.h"
#include "validate/summary.h"

namespace ringsim::tools {

void AddGateCommand(CLI::App& app) {
  struct Args {
    std::string summary, floors, junit;
  };
  auto args = std::make_shared<Args>();
  CLI::App* cmd = app.add_subcommand("gate", "Check a summary.json against accuracy floors (exit 1 when one fails)");
  cmd->add_option("--summary", args->summary, "summary.json of a sweep or validation")->required();
  cmd->add_option("--floors", args->floors, "YAML floors file (tests/accuracy_floors.yaml)")->required();
  cmd->add_option("--junit", args->junit, "Also write JUnit XML here (one testcase per floor)");
  cmd->callback([args]() {
    // Both inputs are read and checked before anything is written.
    const GateFile floors = LoadGateFile(args->floors);
    const Summary summary = LoadSummaryFile(args->summary);
    const std::vector<FloorVerdict> verdicts = EvaluateGate(summary, floors.floors);
    if (!args->junit.empty()) WriteFileAtomic(args->junit, GateJUnitXml(verdicts, args->summary));
    std::fputs(GateTable(verdicts).c_str(), stdout);
    int failed = 0;
    for (const auto& v : verdicts) failed += v.holds ? 0 : 1;
    std::fprintf(stderr, "ringsim gate: %d of %zu floors hold%s\n", static_cast<int>(verdicts.size()) - failed,
                 verdicts.size(), failed ? "" : "; passed");
    std::fflush(stdout);
    // CLI11 returns a RuntimeError's code from App::exit without printing anything.
    if (failed > 0) throw CLI::RuntimeError(1);
  });
}

}  // namespace ringsim::tools
