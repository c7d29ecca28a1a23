#pragma once
// Scenario files (TOML): parsing, `--set` overrides and validation.
// Every rejection is a ScenarioError whose what() is one line:
//   "<file>: <key> = <value>: <what is allowed>"
// The keys, their defaults and ranges are the schema (io/schema.hpp); the
// loader reads every key through it and records what it read in
// Scenario::settings (settingsJson).

#include <stdexcept>
#include <string>
#include <vector>

#include "keepout/io/scenario.hpp"

namespace keepout {

class ScenarioError : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

/// One `--set key.path=value` override. The value is read as a TOML value
/// (number, boolean, array, quoted string); anything else is a bare string.
struct Override {
  std::string path;   // dotted key path, e.g. "controller.alpha", "keep_out.0.half_angle_deg"
  std::string value;  // the text after '='
};

/// Parses "key.path=value". Throws ScenarioError when there is no '=' or the key is empty.
Override parseOverride(const std::string& arg);

/// Loads, overrides and validates a scenario file. Throws ScenarioError.
Scenario loadScenario(const std::string& path, const std::vector<Override>& overrides = {});

/// The same from TOML text; source_name is used in messages.
Scenario parseScenario(const std::string& toml_text, const std::string& source_name,
                       const std::vector<Override>& overrides = {});

}  // namespace keepout
