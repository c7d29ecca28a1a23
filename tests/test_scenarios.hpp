#pragma once
// The tree's scenarios/ in a test: one definition of their path and loading,
// shared by the test files (which a unity build compiles together).

#include <string>
#include <vector>

#include "keepout/io/loader.hpp"

namespace kt {

/// KEEPOUT_SOURCE_DIR/scenarios/file.
inline std::string scenarioPath(const std::string& file) {
  return std::string(KEEPOUT_SOURCE_DIR) + "/scenarios/" + file;
}

/// scenarios/file loaded with the overrides o.
inline keepout::Scenario scenario(const std::string& file, const std::vector<keepout::Override>& o = {}) {
  return keepout::loadScenario(scenarioPath(file), o);
}

}  // namespace kt
