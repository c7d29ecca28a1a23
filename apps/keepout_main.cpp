// keepout: the command-line program. Subcommands live in apps/cmd_*.cpp.
// Exit codes: 0 success; 2 bad input (one line on stderr, nothing written);
// 3 the run stopped because the state left the law's domain; 4 a campaign
// run with --fail-on-violation entered a cone; 5 some runs of a campaign or
// a sweep have status error; 1 other failures.

#include <fmt/format.h>

#include <cstdio>

#include "commands.hpp"

using namespace keepout;

namespace {

int runCli(int argc, char** argv) {
  CLI::App app{"keepout: constrained fixed-time sliding-mode attitude control on SO(3) -- simulator and tools"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "keepout " KEEPOUT_VERSION);
  app.footer(
      "Exit codes: 0 success, 2 bad input (one-line error, nothing written), 3 run stopped because the state\n"
      "left the law's domain (outputs written), 4 montecarlo --fail-on-violation saw a violation (outputs\n"
      "written), 5 montecarlo or sweep: some runs have status error (outputs written), 1 other failure.\n"
      "Theory: docs/theory.md; schema: docs/scenario.md.");
  cli::Command run;
  cli::addSimulateCommand(app, run);
  cli::addCheckCommand(app, run);
  cli::addReportCommand(app, run);
  cli::addMontecarloCommand(app, run);
  cli::addCertifyCommand(app, run);
  cli::addSweepCommand(app, run);
  cli::addCompareCommand(app, run);
  cli::addPlotCommand(app, run);
  cli::addExportCommand(app, run);
  // Each command lists only the exit codes it can return.
  for (CLI::App* sub : app.get_subcommands({})) sub->footer(cli::exitCodesFooter(sub->get_name()));
  // An error is one line, even when it quotes a value with a newline in it.
  const auto oneLine = [](std::string s) {
    for (std::size_t i = 0; (i = s.find_first_of("\r\n", i)) != std::string::npos; i += 2)
      s.replace(i, 1, s[i] == '\n' ? "\\n" : "\\r");
    return s;
  };
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) return app.exit(e);  // --help and --version print and succeed
    // A bad option is bad input like a bad key: one line, the same prefix.
    fmt::print(stderr, "keepout: error: {} (keepout --help lists the commands, keepout COMMAND --help the options)\n",
               oneLine(e.what()));
    return cli::kExitBadInput;
  }
  try {
    return run ? run() : 0;
  } catch (const ScenarioError& e) {
    fmt::print(stderr, "keepout: error: {}\n", oneLine(e.what()));
    return cli::kExitBadInput;
  } catch (const std::exception& e) {
    fmt::print(stderr, "keepout: error: {}\n", oneLine(e.what()));
    return 1;
  }
}

}  // namespace

// Whatever escapes the command's own handlers (a failure to build the
// command line, or to print an error) is still exit code 1, never
// std::terminate.
int main(int argc, char** argv) {
  try {
    return runCli(argc, argv);
  } catch (...) {
    std::fputs("keepout: error: unexpected failure\n", stderr);
    return 1;
  }
}
