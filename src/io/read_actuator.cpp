// The loader's [actuator]: the ideal actuator's box, or the reaction wheels
// of [actuator.wheels] (docs/actuators.md). Runs right after the inertia:
// with wheels, the plant's J is the locked inertia minus the wheels' spin
// inertia about their axes (W1), and the laws read J.

#include <numbers>
#include <Eigen/Cholesky>
#include <algorithm>

#include "loader_parts.hpp"

namespace keepout::detail {

namespace {

constexpr double kRadPerSecPerRpm = std::numbers::pi / 30.0;

/// The spin axes of a built-in layout.
std::vector<Vec3> layoutAxes(const std::string& layout, const Section& w) {
  if (layout == "orthogonal3") return {Vec3::UnitX(), Vec3::UnitY(), Vec3::UnitZ()};
  const double c = w.number("cant_deg") * kRadPerDeg;  // pyramid4
  std::vector<Vec3> axes;
  for (int i = 0; i < 4; ++i) {
    const double psi = i * std::numbers::pi / 2.0;
    axes.emplace_back(std::sin(c) * std::cos(psi), std::sin(c) * std::sin(psi), std::cos(c));
  }
  return axes;
}

/// One wheel: each value from its own table when given, else the set's.
WheelSpec readWheel(const Section& set, const Section* own, const Vec3& axis) {
  const auto num = [&](std::string_view k) { return own && own->has(k) ? own->number(k) : set.number(k); };
  const auto given = [&](std::string_view k) { return (own && own->has(k)) || set.has(k); };
  WheelSpec s;
  s.axis_B = axis;
  s.spin_inertia = num("spin_inertia");
  s.max_torque = num("max_torque");
  s.max_speed = num("max_speed_rpm") * kRadPerSecPerRpm;
  s.initial_speed = num("initial_speed_rpm") * kRadPerSecPerRpm;
  s.viscous = num("viscous");
  s.coulomb = num("coulomb");
  s.stribeck = num("stribeck");
  s.stribeck_speed = num("stribeck_speed_rpm") * kRadPerSecPerRpm;
  s.min_torque = num("min_torque");
  if (given("max_power")) s.max_power = num("max_power");
  const Section& where_speed = own && own->has("initial_speed_rpm") ? *own : set;
  if (std::abs(s.initial_speed) > s.max_speed)
    where_speed.failAs("initial_speed_rpm", "0",
                       fmt::format("|initial_speed_rpm| must be <= max_speed_rpm = {:.6g}", s.max_speed / kRadPerSecPerRpm));
  const Section& where_dead = own && own->has("min_torque") ? *own : set;
  if (s.min_torque >= s.max_torque)
    where_dead.failAs("min_torque", "0", fmt::format("must be below max_torque = {:.6g} N m", s.max_torque));
  return s;
}

WheelArray readWheels(const Section& w, Scenario& s) {
  const std::string layout = w.choice("layout");
  w.rejectUnused(layout);
  std::vector<WheelSpec> specs;
  if (layout == "custom") {
    const std::size_t n = w.tableCount("wheel");
    for (std::size_t i = 0; i < n; ++i) {
      const Section own = w.subAt("wheel", i);
      specs.push_back(readWheel(w, &own, readDirection(own, "axis", s.warnings)));
    }
  } else {
    for (const Vec3& axis : layoutAxes(layout, w)) specs.push_back(readWheel(w, nullptr, axis));
  }
  const std::vector<int> failed = w.integers("failed");
  for (std::size_t k = 0; k < failed.size(); ++k) {
    const int i = failed[k];
    if (i > static_cast<int>(specs.size()))
      w.fail("failed", fmt::format("wheel {} does not exist: the {} layout has {} wheels (numbered from 1)", i, layout,
                                   specs.size()));
    if (std::find(failed.begin(), failed.begin() + static_cast<long>(k), i) != failed.begin() + static_cast<long>(k))
      w.fail("failed", fmt::format("lists wheel {} twice", i));
    specs[static_cast<std::size_t>(i - 1)].failed = true;
  }
  try {
    return WheelArray::make(specs);
  } catch (const std::invalid_argument& e) {
    // Every per-wheel value is range-checked above; what is left is the span.
    w.failAs(failed.empty() ? "layout" : "failed", "[]", e.what());
  }
}

}  // namespace

void readActuator(const Section& a, Scenario& s) {
  const std::string type = a.choice("type");
  a.rejectUnused(type);
  if (type == "ideal") {
    if (a.has("wheels")) a.fail("wheels", "not used with type = \"ideal\" (only with type = \"wheels\")");
    if (a.has("max_torque")) {
      s.actuator.enabled = true;
      s.actuator.max_torque = a.vec3("max_torque");
    }
    return;
  }
  const Section w = a.sub("wheels");
  if (!w.present()) a.fail("type", "needs an [actuator.wheels] table (docs/actuators.md)");
  s.wheels = readWheels(w, s);
  const Mat3 J = s.inertia_B - s.wheels->spinInertiaB();
  if (Eigen::LLT<Mat3>(J).info() != Eigen::Success)
    w.fail("spin_inertia", "is too large: the spacecraft inertia minus the wheels' spin inertia about their axes "
                           "(docs/actuators.md, (W1)) is not positive-definite");
  s.inertia_B = J;
}

}  // namespace keepout::detail
