// keepout._core, runs: keepout::simulate (the CLI's `simulate` without the
// files and the progress bar), its trajectory as numpy columns, and the CLI's
// two files from keepout::writeRun.

#include <pybind11/stl.h>

#include <string>

#include "_bind.hpp"
#include "_bind_arrays.hpp"
#include "keepout/io/output.hpp"
#include "keepout/simulation/simulator.hpp"

namespace keepout::bind {

namespace {

struct CoreResult {
  Problem problem;  // what ran: the writers take its geometry and settings
  SimulationResult r;
  int n_cones = 0;
};

CoreResult runSimulation(const CoreScenario& c, bool keep_trajectory) {
  CoreResult out;
  out.problem = c.sc;
  out.n_cones = c.sc.cones.size();
  if (keep_trajectory) requireTrajectoryFits(c.sc, c.sc.source);  // ScenarioError, as the CLI refuses it
  SimulationOptions opt;
  opt.keep_trajectory = keep_trajectory;
  py::gil_scoped_release nogil;
  out.r = simulate(c.sc, opt);
  return out;
}

/// (names in trajectory.csv order, {name: float64 array}, status list of
/// str), from the one table that trajectory.csv is written from
/// (keepout::trajectoryColumns). Cells the CSV leaves empty are NaN.
py::tuple resultColumns(const CoreResult& res) {
  const py::tuple cols = columnArrays(trajectoryColumns(TrajectoryLayout::of(res.problem)), res.r.samples);
  py::dict arrays = cols[1];
  const py::object status = arrays.attr("pop")("status");
  return py::make_tuple(cols[0], arrays, status);
}

std::string summaryText(const CoreResult& res) { return summaryJson(res.problem, res.r.summary).dump(); }

void writeResult(const CoreResult& res, const std::string& dir) {
  py::gil_scoped_release nogil;
  writeRun(dir, res.problem, res.r);
}

}  // namespace

void bindRun(py::module_& m) {
  py::class_<CoreResult>(m, "Result")
      .def_property_readonly("n_cones", [](const CoreResult& r) { return r.n_cones; })
      .def_property_readonly("n_rows", [](const CoreResult& r) { return r.r.samples.size(); })
      .def_property_readonly("status", [](const CoreResult& r) { return std::string(toString(r.r.summary.status)); })
      .def("columns", &resultColumns)
      .def("summary_json", &summaryText)
      .def("csv_text", [](const CoreResult& r) { return trajectoryCsv(r.r, r.problem); })
      .def("write", &writeResult, py::arg("dir"));

  m.def("simulate", &runSimulation, py::arg("scenario"), py::arg("keep_trajectory") = true);
  m.def("trajectory_header", [](int n_cones) { return trajectoryHeader(n_cones); }, py::arg("n_cones"));
  m.def("trajectory_columns",
        [](int n_cones, int n_wheels) { return columnInfo(trajectoryColumns(TrajectoryLayout::keepOut(n_cones, false, n_wheels))); },
        py::arg("n_cones"), py::arg("n_wheels") = 0);
}

}  // namespace keepout::bind
