#include <fmt/format.h>
#include <unistd.h>

#include <algorithm>
#include <limits>
#include <thread>

#include "keepout/limits.hpp"

#include "commands.hpp"

namespace keepout::cli {

std::vector<Override> parseOverrides(const std::vector<std::string>& sets) {
  std::vector<Override> out;
  out.reserve(sets.size());
  for (const std::string& s : sets) out.push_back(parseOverride(s));
  return out;
}

CLI::Option* addSeedOption(CLI::App* sub, std::uint64_t& seed, const std::string& help) {
  const CLI::Validator whole(
      [](const std::string& text) -> std::string {
        static const std::string max = std::to_string(std::numeric_limits<std::uint64_t>::max());
        const bool digits = !text.empty() && text.size() <= max.size() &&
                            std::all_of(text.begin(), text.end(), [](char c) { return c >= '0' && c <= '9'; });
        if (digits && (text.size() < max.size() || text <= max)) return "";
        return fmt::format("{}: must be a whole number from 0 to {}", text, max);  // after CLI11's "--seed: "
      },
      "0 .. 2^64 - 1");
  return sub->add_option("--seed", seed, help)->check(whole)->capture_default_str();
}

int workerThreads(int requested, long n) {
  if (requested < 0)
    throw ScenarioError(fmt::format("--threads = {}: must be >= 1 (or left out: the machine's core count)", requested));
  const long wanted = requested > 0 ? requested : static_cast<long>(std::max(1U, std::thread::hardware_concurrency()));
  return static_cast<int>(std::clamp(std::min(wanted, n), 1L, static_cast<long>(limits::kMaxThreads)));
}

void checkRunCount(const std::string& what, long n) {
  if (n < 1 || n > limits::kMaxCampaignRuns)
    // The Dask CLI (python/keepout/dask_mc.py) words it the same: an integer in [1, limits::kMaxCampaignRuns].
    throw ScenarioError(fmt::format("{} = {}: must be an integer in [1, {}]", what, n, limits::kMaxCampaignRuns));
}

ProgressBar::ProgressBar(std::string unit)
    : unit_(std::move(unit)), enabled_(isatty(STDERR_FILENO) != 0), t0_(std::chrono::steady_clock::now()), last_(t0_) {}

void ProgressBar::operator()(long done, long total, const std::string& extra) {
  if (!enabled_) return;
  const auto now = std::chrono::steady_clock::now();
  const bool end = done >= total;
  if (!end && done > 0 && now - last_ < std::chrono::milliseconds(100)) return;
  last_ = now;
  const double elapsed = std::chrono::duration<double>(now - t0_).count();
  const double f = total > 0 ? std::min(1.0, static_cast<double>(done) / static_cast<double>(total)) : 1.0;
  const int width = 30, n = static_cast<int>(f * width);
  const std::string eta = end ? fmt::format("done in {:.1f} s", elapsed)
                              : done > 0 ? fmt::format("ETA {:.0f} s", elapsed * (1.0 - f) / f) : std::string("ETA -");
  fmt::print(stderr, "\r[{}{}] {:3.0f}% {}/{} {}{}{}, {}   ", std::string(n, '#'), std::string(width - n, ' '),
             100.0 * f, done, total, unit_, extra.empty() ? "" : ", ", extra, eta);
  if (end) fmt::print(stderr, "\n");
  std::fflush(stderr);
}

std::string exitCodesFooter(const std::string& command) {
  std::string codes = "Exit codes: 0 success, 2 bad input (one-line error, nothing written)";
  if (command == "simulate") codes += ", 3 run stopped because the state left the law's domain (outputs written)";
  if (command == "montecarlo") codes += ", 4 --fail-on-violation saw a violation (outputs written)";
  if (command == "montecarlo" || command == "sweep")
    codes += ", 5 some runs have status error: see their detail (outputs written)";
  return codes + ", 1 other failure.";
}

std::string shellQuote(const std::string& s) {
  const bool plain = !s.empty() && s.find_first_not_of("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ"
                                                       "0123456789_./=,:+-@%") == std::string::npos;
  if (plain) return s;
  std::string q = "'";
  for (char ch : s) q += ch == '\'' ? std::string("'\\''") : std::string(1, ch);
  return q + "'";
}

void printWarnings(const std::vector<std::string>& warnings) {
  for (const std::string& w : warnings) fmt::print(stderr, "keepout: warning: {}\n", w);
}

}  // namespace keepout::cli
