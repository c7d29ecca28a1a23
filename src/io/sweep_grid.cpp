#include "keepout/io/sweep_grid.hpp"

#include <fmt/format.h>

namespace keepout {

SweepAxis parseSweepAxis(const std::string& arg) {
  const Override o = parseOverride(arg);
  SweepAxis a{o.path, {}};
  int depth = 0;
  std::string cur;
  for (const char c : o.value) {
    if (c == '[' || c == '{') ++depth;
    if (c == ']' || c == '}') --depth;
    if (c == ',' && depth == 0) {
      a.values.push_back(cur);
      cur.clear();
    } else {
      cur += c;
    }
  }
  a.values.push_back(cur);
  for (const std::string& v : a.values)
    if (v.find_first_not_of(" \t") == std::string::npos)
      throw ScenarioError(fmt::format("--set {}: empty value in the list; write key=v1,v2,...", arg));
  return a;
}

std::vector<SweepCase> loadSweepGrid(const std::string& path, const std::vector<Override>& base,
                                     const std::vector<SweepAxis>& axes) {
  // The grid, last axis fastest.
  std::vector<std::vector<std::string>> grid{{}};
  for (const SweepAxis& a : axes) {
    std::vector<std::vector<std::string>> next;
    for (const auto& g : grid)
      for (const std::string& v : a.values) {
        next.push_back(g);
        next.back().push_back(v);
      }
    grid = std::move(next);
  }
  std::vector<SweepCase> cases;
  for (const auto& g : grid) {
    std::vector<Override> o = base;
    for (std::size_t i = 0; i < axes.size(); ++i) o.push_back({axes[i].key, g[i]});
    Scenario sc = loadScenario(path, o);
    cases.push_back({g, static_cast<const Problem&>(sc), sc.montecarlo});
  }
  return cases;
}

}  // namespace keepout
