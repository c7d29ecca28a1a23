#pragma once
// A scenario: the validated problem of a TOML file (simulation/problem.hpp)
// plus what only the file knows: where it came from and the settings of the
// campaigns run on it. Built by loadScenario() (io/loader.hpp); the schema
// and every default are documented in docs/scenario.md.

#include <string>

#include <nlohmann/json.hpp>

#include "keepout/campaign/dispersion.hpp"
#include "keepout/simulation/problem.hpp"

namespace keepout {

/// A Scenario is-a Problem: simulate(), disperse() and the laws take the
/// Problem part, the io layer adds the file's provenance and campaign keys.
struct Scenario : Problem {
  std::string source;                 // file path it was loaded from ("" if built in code)
  DispersionSpec montecarlo;          // [montecarlo]: used by `keepout montecarlo` and sweeps
  bool strict_assumption3 = false;    // `constraints.strict_assumption3`: overlap is an error
  nlohmann::ordered_json settings = nlohmann::ordered_json::object();  // every key as read (io/schema.hpp, settingsJson)
};

}  // namespace keepout
