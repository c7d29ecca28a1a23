// keepout._core, the analyses of `keepout check` (keepout::checkProblem,
// campaign/check.hpp) as a dict: the numbers the CLI prints, before
// formatting. Angles become degrees (names ending in _deg), by the factor the
// CLI uses; everything else keeps its SI unit, named in the key.

#include <pybind11/stl.h>

#include "_bind.hpp"
#include "_bind_arrays.hpp"
#include "keepout/campaign/check.hpp"

namespace keepout::bind {

namespace {

py::list constraintsList(const Problem& p, const std::vector<ConstraintCheck>& cs) {
  py::list out;
  for (int i = 0; i < p.cones.size(); ++i) {
    const ConstraintCheck& c = cs[static_cast<std::size_t>(i)];
    py::dict d;
    d["name"] = constraintName(p, i);
    d["kind"] = toString(p.cones[i].kind);
    d["sensor"] = sensorName(p, p.cones[i].sensor);
    d["half_angle_deg"] = c.half_angle_rad * kRadToDeg;
    d["initial_margin_deg"] = c.initial_margin_rad * kRadToDeg;
    d["desired_margin_deg"] = c.desired_margin_rad * kRadToDeg;
    d["initial_m"] = c.initial_m;
    d["desired_m"] = c.desired_m;
    out.append(d);
  }
  return out;
}

py::object viabilityDict(const Problem& p, const std::optional<ViabilityCheck>& v) {
  if (!v) return py::none();
  py::dict d;
  d["viable"] = v->viable;
  d["barrier_deg"] = v->barrier_rad * kRadToDeg;
  d["constraint"] = v->constraint >= 0 ? constraintName(p, v->constraint) : std::string("terminal");
  d["braking"] = toString(v->bound);
  d["min_max_torque_Nm"] = v->min_max_torque_Nm;
  d["guaranteed_brake_Nm"] = v->guaranteed_brake_Nm;
  d["kinetic_energy_J"] = v->kinetic_energy_J;
  d["stopping_angle_deg"] = v->stopping_angle_rad * kRadToDeg;
  d["margin_minus_buffer_deg"] = v->margin_minus_buffer_rad * kRadToDeg;
  d["closing_share"] = v->closing_share;
  return d;
}

py::object torqueLimitDict(const std::optional<TorqueLimitCheck>& c) {
  if (!c) return py::none();
  py::dict d;
  d["max_torque_Nm"] = vector3(c->max_torque_B);
  d["initial_torque_Nm"] = vector3(c->initial_torque_B);
  d["peak_torque_Nm"] = vector3(c->peak_torque_B);
  d["binds"] = c->binds;
  d["ratio"] = c->ratio;
  return d;
}

py::object slewDict(const std::optional<SlewCheck>& s) {
  if (!s) return py::none();
  py::dict d;
  d["angle_deg"] = s->angle_rad * kRadToDeg;
  d["axis"] = vector3(s->axis_B);
  d["inertia_kgm2"] = s->inertia_kgm2;
  d["torque_capacity_Nm"] = s->torque_capacity_Nm;
  d["torque_Nm"] = s->torque_Nm;
  d["momentum_Nms"] = s->momentum_Nms;
  d["min_time_s"] = s->min_time_s ? py::object(py::float_(*s->min_time_s)) : py::none();
  d["fits"] = s->fits;
  return d;
}

py::object wheelsDict(const std::optional<WheelCheck>& w) {
  if (!w) return py::none();
  py::dict d;
  d["wheels"] = w->wheels;
  d["working"] = w->working;
  d["max_torque_Nm"] = w->max_torque_Nm;
  d["max_momentum_Nms"] = w->max_momentum_Nms;
  d["max_speed_rpm"] = w->max_speed_rpm;
  d["momentum_need_Nms"] = w->momentum_need_Nms;
  d["momentum_ratio"] = w->momentum_ratio;
  d["momentum_t_s"] = w->momentum_t_s;
  d["torque_need_Nm"] = w->torque_need_Nm;
  d["torque_ratio"] = w->torque_ratio;
  d["torque_t_s"] = w->torque_t_s;
  d["slew"] = slewDict(w->slew);
  return d;
}

py::dict checkDict(const CoreScenario& c) {
  CheckReport r;
  {
    py::gil_scoped_release nogil;  // up to two nominal runs
    r = checkProblem(c.sc);
  }
  py::dict d;
  d["constraints"] = constraintsList(c.sc, r.constraints);
  d["viability"] = viabilityDict(c.sc, r.viability);
  d["torque_limit"] = torqueLimitDict(r.torque_limit);
  d["wheels"] = wheelsDict(r.wheels);
  return d;
}

}  // namespace

void bindCheck(py::module_& m) { m.def("check", &checkDict, py::arg("scenario")); }

}  // namespace keepout::bind
