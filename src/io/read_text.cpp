#include "read_text.hpp"

#include <fmt/format.h>

#include <filesystem>
#include <fstream>

#include "keepout/io/loader.hpp"

namespace keepout::detail {

std::string readText(const std::string& path, std::size_t max_bytes, std::string_view why) {
  std::ifstream in(path, std::ios::binary);
  if (!in || std::filesystem::is_directory(path)) throw ScenarioError(fmt::format("{}: cannot open file", path));
  std::string text;
  char buf[1 << 16];
  while (in.read(buf, sizeof buf), in.gcount() > 0) {
    text.append(buf, static_cast<std::size_t>(in.gcount()));
    if (text.size() > max_bytes)
      throw ScenarioError(fmt::format("{}: the file is larger than {} MiB{} (docs/scenario.md, \"Limits\"): is it "
                                      "the right file?",
                                      path, max_bytes >> 20, why));
  }
  return text;
}

}  // namespace keepout::detail
