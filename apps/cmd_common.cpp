#include <fmt/format.h>

#include "commands.hpp"

namespace keepout::cli {

std::vector<Override> parseOverrides(const std::vector<std::string>& sets) {
  std::vector<Override> out;
  for (const std::string& s : sets) out.push_back(parseOverride(s));
  return out;
}

std::string exitCodesFooter(const std::string& command) {
  std::string codes = "Exit codes: 0 success, 2 bad input (one-line error, nothing written)";
  if (command == "simulate") codes += ", 3 run stopped because the state left the law's domain (outputs written)";
  if (command == "montecarlo") codes += ", 4 --fail-on-violation saw a violation (outputs written)";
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
