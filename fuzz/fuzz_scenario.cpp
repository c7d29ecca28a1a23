// libFuzzer harness (make fuzz, scripts/fuzz.sh): a scenario file's text
// through the loader, then, when it loads, a short simulation of it.
//
// The contract under test is the CLI's: bad input is a ScenarioError (exit
// 2, one line); anything else that escapes, a crash, a sanitizer report, a
// hang or a NaN torque is a finding. The run is cut to at most 20 control
// steps of at most 4 substeps, so one input costs milliseconds, not the
// scenario's duration.

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>

#include "keepout/io/loader.hpp"
#include "keepout/simulation/simulator.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  keepout::Scenario sc;
  try {
    sc = keepout::parseScenario(text, "fuzz.toml", {});
  } catch (const keepout::ScenarioError&) {
    return 0;  // refused, as the CLI refuses it
  }
  sc.sim.duration = sc.sim.control_period * static_cast<double>(std::min(sc.sim.steps(), 20L));
  sc.sim.substeps = std::min(sc.sim.substeps, 4);
  keepout::SimulationOptions opt;
  opt.keep_trajectory = true;
  const keepout::SimulationResult r = keepout::simulate(sc, opt);
  for (const keepout::TrajectorySample& x : r.samples)
    if (!x.tau.allFinite() || !x.omega_B.allFinite()) std::abort();  // never a silent NaN
  return 0;
}
