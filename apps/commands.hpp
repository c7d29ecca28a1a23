#pragma once
// The keepout subcommands. Each add*Command registers its subcommand on the
// app; when that subcommand is chosen, its parse callback stores the action
// to run in `run`. Exit codes are those of apps/keepout_main.cpp.

#include <CLI/CLI.hpp>
#include <chrono>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "keepout/io/loader.hpp"

namespace keepout::cli {

using Command = std::function<int()>;

inline constexpr int kExitBadInput = 2;
inline constexpr int kExitDomain = 3;
inline constexpr int kExitViolation = 4;  // montecarlo --fail-on-violation
inline constexpr int kExitRunErrors = 5;  // montecarlo, sweep: some runs have status error (outputs written)

void addSimulateCommand(CLI::App& app, Command& run);
void addCheckCommand(CLI::App& app, Command& run);
void addReportCommand(CLI::App& app, Command& run);
void addMontecarloCommand(CLI::App& app, Command& run);
void addCertifyCommand(CLI::App& app, Command& run);
void addSweepCommand(CLI::App& app, Command& run);
void addCompareCommand(CLI::App& app, Command& run);
void addPlotCommand(CLI::App& app, Command& run);
void addExportCommand(CLI::App& app, Command& run);

/// --set values to overrides (throws ScenarioError on a malformed one).
std::vector<Override> parseOverrides(const std::vector<std::string>& sets);

/// The help footer of a command: the exit codes it can return (3 only for
/// simulate, 4 only for montecarlo, 5 for montecarlo and sweep).
std::string exitCodesFooter(const std::string& command);

/// s as one POSIX shell word: as it is when it holds only characters the
/// shell leaves alone, else in single quotes (a ' inside written '\'').
std::string shellQuote(const std::string& s);

/// The one progress bar of every long command (simulate, montecarlo, sweep,
/// compare), on stderr and only when stderr is a terminal:
///   [############                  ]  40% 400/1000 runs, 2 violated, ETA 12 s
/// Redrawn at most ten times a second, and once at the end.
class ProgressBar {
 public:
  explicit ProgressBar(std::string unit);  // what is counted: "runs", "steps", "grid points"
  void operator()(long done, long total, const std::string& extra = "");

 private:
  std::string unit_;
  bool enabled_;
  std::chrono::steady_clock::time_point t0_, last_;
};

/// Prints each warning to stderr as "keepout: warning: ...".
void printWarnings(const std::vector<std::string>& warnings);

// Options parsed like keys (docs/montecarlo.md, "Options"): each value checked
// against its range before any work, refused in one line (exit 2).

/// Registers --seed on sub: a decimal whole number 0 .. 2^64 - 1, refused
/// with a sign, another character or more than 64 bits (CLI11 alone would
/// wrap "-1" to 2^64 - 1 and clamp 2^64 to it).
CLI::Option* addSeedOption(CLI::App* sub, std::uint64_t& seed, const std::string& help);

/// The worker threads for n items: `requested` (0: the machine's core
/// count) capped at n and at limits::kMaxThreads (a thread per item is the
/// most that can help). Throws ScenarioError for requested < 0.
int workerThreads(int requested, long n);

/// Throws ScenarioError unless 1 <= n <= limits::kMaxCampaignRuns: `what`
/// names the option ("--runs") or the product it is ("--runs x grid points").
void checkRunCount(const std::string& what, long n);

}  // namespace keepout::cli
