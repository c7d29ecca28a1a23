// keepout._core, scenarios: the Scenario type, ScenarioError, and loading a
// scenario the CLI's way (keepout::parseScenario on the file's text, with
// the CLI's override parser), keeping the text so that with_overrides re-runs
// the loader on it.

#include <pybind11/stl.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "_bind.hpp"
#include "keepout/io/schema.hpp"
#include "_bind_arrays.hpp"
#include "keepout/control/bounds.hpp"
#include "keepout/io/output.hpp"

namespace keepout::bind {

namespace {

std::vector<Override> toOverrides(const std::vector<std::string>& args) {
  std::vector<Override> out;
  for (const std::string& a : args) out.push_back(parseOverride(a));  // the CLI's parser, the CLI's messages
  return out;
}

CoreScenario parseText(const std::string& text, const std::string& source, const std::vector<std::string>& sets) {
  CoreScenario c;
  c.text = text;
  c.source = source;
  c.overrides = toOverrides(sets);
  {
    py::gil_scoped_release nogil;
    c.sc = parseScenario(c.text, c.source, c.overrides);
  }
  return c;
}

/// loadScenario(path, overrides), keeping the text: loadScenario is "read the
/// file, then parseScenario(text, path, overrides)", and a file that cannot
/// be read is reported by loadScenario itself (the CLI's message).
CoreScenario loadFile(const std::string& path, const std::vector<std::string>& sets) {
  const std::vector<Override> ovr = toOverrides(sets);
  std::ifstream in(path, std::ios::binary);
  if (!in || std::filesystem::is_directory(path)) {
    loadScenario(path, ovr);  // throws "<path>: cannot open file"
    throw ScenarioError(path + ": cannot open file");
  }
  std::ostringstream text;
  text << in.rdbuf();
  CoreScenario c;
  c.text = text.str();
  c.source = path;
  c.overrides = ovr;
  {
    py::gil_scoped_release nogil;
    c.sc = parseScenario(c.text, c.source, c.overrides);
  }
  return c;
}

CoreScenario withOverrides(const CoreScenario& base, const std::vector<std::string>& sets) {
  CoreScenario c;
  c.text = base.text;
  c.source = base.source;
  c.overrides = base.overrides;
  for (Override& o : toOverrides(sets)) c.overrides.push_back(std::move(o));
  {
    py::gil_scoped_release nogil;
    c.sc = parseScenario(c.text, c.source, c.overrides);
  }
  return c;
}

// Each constraint as summary.json states it: the zone's own axis and
// half-angle, its kind, its sensor's name and boresight (what
// keepout.potential takes per cone).
py::list conesList(const Problem& p) {
  py::list out;
  for (int i = 0; i < p.cones.size(); ++i) {
    const Cone& c = p.cones[i];
    py::dict d;
    d["name"] = constraintName(p, i);
    d["kind"] = toString(c.kind);
    d["sensor"] = sensorName(p, c.sensor);
    d["boresight"] = vector3(c.g);
    d["axis"] = vector3(c.zoneAxis());
    d["half_angle_deg"] = c.zoneHalfAngle() * kRadToDeg;
    d["axis_rate"] = vector3(c.axis_rate);
    out.append(d);
  }
  return out;
}

py::list sensorsList(const Problem& p) {
  py::list out;
  for (int k = 0; k < p.cones.sensorCount(); ++k) {
    py::dict d;
    d["name"] = sensorName(p, k);
    d["boresight"] = vector3(p.cones.boresight(k));
    out.append(d);
  }
  return out;
}

// The keys of one scenario table as the run uses them, file value or default:
// the schema's echo (keepout::settingsJson), so a new key appears here by
// itself. Values the loader derives from the keys are added by name.
py::dict settingsDict(const CoreScenario& c, const char* table) {
  return py::module_::import("json").attr("loads")(settingsJson(c.sc, table).dump());
}

py::dict controllerDict(const CoreScenario& c) {
  const ControllerSpec& spec = c.sc.controller;
  py::dict d = settingsDict(c, "controller");
  d["lambda"] = spec.ftsmc.lambda;  // resolved when the key is "auto"
  d["lambda_auto"] = spec.lambda_auto;
  d["lambda_smallest"] = spec.lambda_smallest;
  d["tau_bar_d"] = spec.ftsmc.tau_bar_d;
  d["constrained"] = spec.ftsmc.constrained;
  return d;
}

py::dict simulationDict(const CoreScenario& c) {
  py::dict d = settingsDict(c, "simulation");
  d["steps"] = c.sc.sim.steps();
  return d;
}

// The same keys and values as summary.json (keepout::boundsJson), plus has_cones.
py::dict boundsDict(const CoreScenario& c) {
  const PaperBounds b = computeBounds(c.sc.controller.ftsmc, c.sc.cones, c.sc.initial.R_NB, c.sc.R_ND0);
  py::dict d = py::module_::import("json").attr("loads")(boundsJson(b).dump());
  d["has_cones"] = b.has_cones;
  return d;
}

std::vector<std::string> overrideTexts(const CoreScenario& c) {
  std::vector<std::string> out;
  for (const Override& o : c.overrides) out.push_back(o.path + "=" + o.value);
  return out;
}

}  // namespace

void bindScenario(py::module_& m) {
  // ScenarioError is a ValueError whose message is exactly what() of the C++
  // keepout::ScenarioError, i.e. the CLI's line minus "keepout: error: ".
  static py::exception<ScenarioError> scenario_error(m, "ScenarioError", PyExc_ValueError);
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const ScenarioError& e) {
      scenario_error(e.what());
    }
  });

  py::class_<CoreScenario>(m, "Scenario")
      .def_property_readonly("name", [](const CoreScenario& c) { return c.sc.name; })
      .def_property_readonly("source", [](const CoreScenario& c) { return c.source; })
      .def_property_readonly("text", [](const CoreScenario& c) { return c.text; })
      .def_property_readonly("overrides", &overrideTexts)
      .def_property_readonly("law", [](const CoreScenario& c) { return std::string(toString(c.sc.controller.law)); })
      .def_property_readonly("inertia", [](const CoreScenario& c) { return matrix(c.sc.inertia_B); })
      .def_property_readonly("boresight", [](const CoreScenario& c) { return vector3(c.sc.cones.boresight()); })
      .def_property_readonly("cones", [](const CoreScenario& c) { return conesList(c.sc); })
      .def_property_readonly("sensors", [](const CoreScenario& c) { return sensorsList(c.sc); })
      .def_property_readonly("initial_R", [](const CoreScenario& c) { return matrix(c.sc.initial.R_NB); })
      .def_property_readonly("initial_omega", [](const CoreScenario& c) { return vector3(c.sc.initial.omega_BN_B); })
      .def_property_readonly("desired_R", [](const CoreScenario& c) { return matrix(c.sc.R_ND0); })
      .def_property_readonly("desired_omega", [](const CoreScenario& c) { return vector3(c.sc.omega_DN_D); })
      .def_property_readonly("controller", &controllerDict)
      .def_property_readonly("disturbance", [](const CoreScenario& c) { return settingsDict(c, "disturbance"); })
      .def_property_readonly("simulation", &simulationDict)
      .def_property_readonly("max_torque", [](const CoreScenario& c) -> py::object {
        return c.sc.actuator.enabled ? py::object(vector3(c.sc.actuator.max_torque)) : py::object(py::none());
      })
      .def_property_readonly("strict_assumption3", [](const CoreScenario& c) { return c.sc.strict_assumption3; })
      .def_property_readonly("assumption3_holds", [](const CoreScenario& c) { return c.sc.assumption3_holds; })
      .def_property_readonly("warnings", [](const CoreScenario& c) { return c.sc.warnings; })
      .def("bounds", &boundsDict)
      .def("reference_at", [](const CoreScenario& c, double t) {
        const AttitudeReference ref = c.sc.referenceAt(t);
        return py::make_tuple(matrix(ref.R_ND), vector3(ref.omega_DN_D), vector3(ref.omega_dot_DN_D));
      });

  m.def("load_file", &loadFile, py::arg("path"), py::arg("overrides"));
  m.def("parse_text", &parseText, py::arg("text"), py::arg("source"), py::arg("overrides"));
  m.def("with_overrides", &withOverrides, py::arg("scenario"), py::arg("overrides"));
  m.def("parse_override", [](const std::string& arg) {
    const Override o = parseOverride(arg);
    return py::make_tuple(o.path, o.value);
  });
}

}  // namespace keepout::bind
