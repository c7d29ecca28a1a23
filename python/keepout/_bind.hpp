#pragma once
// keepout._core: what the binding files share. Each _bind_<domain>.cpp
// defines one bind<Domain>(module) that _core.cpp calls; the scenario type
// comes first, because the other domains take it as an argument.

#include <pybind11/pybind11.h>

#include <string>
#include <vector>

#include "keepout/io/loader.hpp"

namespace keepout::bind {

namespace py = pybind11;

/// A validated scenario plus what it was built from, so that with_overrides
/// re-runs the loader on the same text with more overrides.
struct CoreScenario {
  std::string text;                  // the TOML text (file content, or generated from a dict)
  std::string source;                // the file path as given, or the from_dict label
  std::vector<Override> overrides;   // in order
  Scenario sc;
};

void bindScenario(py::module_& m);    // _bind_scenario.cpp: Scenario, ScenarioError, loading
void bindRun(py::module_& m);         // _bind_run.cpp: simulate, Result, trajectory columns
void bindMonteCarlo(py::module_& m);  // _bind_montecarlo.cpp: montecarlo, McRows and its dict of numpy columns
void bindEvaluate(py::module_& m);    // _bind_evaluate.cpp: evaluate, margins, admissible, potential
void bindSo3(py::module_& m);         // _bind_so3.cpp: the batched SO(3) helpers, tolerances
void bindCheck(py::module_& m);       // _bind_check.cpp: check, the analyses of `keepout check`

}  // namespace keepout::bind
