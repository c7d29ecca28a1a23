#include <fmt/format.h>

#include "commands.hpp"

namespace keepout::cli {

std::vector<Override> parseOverrides(const std::vector<std::string>& sets) {
  std::vector<Override> out;
  for (const std::string& s : sets) out.push_back(parseOverride(s));
  return out;
}

void printWarnings(const std::vector<std::string>& warnings) {
  for (const std::string& w : warnings) fmt::print(stderr, "keepout: warning: {}\n", w);
}

}  // namespace keepout::cli
