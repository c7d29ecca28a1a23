// keepout._core: the pybind11 bindings behind the Python package `keepout`.
//
// Everything numerical runs in the C++ library, on the same code path as the
// CLI: loading goes through keepout::parseScenario (the body of
// loadScenario), runs through keepout::simulate, the law through
// keepout::makeController, outputs through keepout::summaryJson / writeRun
// and the column tables of keepout/io/columns.hpp. The batch functions loop
// in C++ with the GIL released; a single state is a batch of one, so a
// batch result equals the one-by-one results bit for bit.
//
// One file per domain (declared in _bind.hpp), with the shared array
// helpers in _bind_arrays.hpp:
//   _bind_scenario.cpp    Scenario, ScenarioError, load_file / parse_text / with_overrides
//   _bind_run.cpp         simulate, Result, trajectory_header / trajectory_columns
//   _bind_montecarlo.cpp  montecarlo, McRows (columns, files, the dict of numpy columns it pickles as)
//   _bind_evaluate.cpp    evaluate, margins, admissible, potential
//   _bind_so3.cpp         so3_*, quaternions, tolerances
//   _bind_check.cpp       check (keepout::checkProblem)

#include <pybind11/pybind11.h>

#include "_bind.hpp"

#ifndef KEEPOUT_VERSION
#define KEEPOUT_VERSION "0.0.0"
#endif

PYBIND11_MODULE(_core, m) {
  m.doc() = "keepout._core: bindings of the keepout C++ library (use the `keepout` package, not this module)";
  m.attr("__version__") = KEEPOUT_VERSION;
  // The scenario type first: the other domains take it as an argument.
  keepout::bind::bindScenario(m);
  keepout::bind::bindRun(m);
  keepout::bind::bindMonteCarlo(m);
  keepout::bind::bindEvaluate(m);
  keepout::bind::bindSo3(m);
  keepout::bind::bindCheck(m);
}
