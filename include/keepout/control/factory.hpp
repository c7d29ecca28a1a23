#pragma once
// The controller of a scenario: one place that maps `controller.law` to a
// law, and the per-law default gains of the scenario schema.

#include <memory>

#include "keepout/scenario/scenario.hpp"

namespace keepout {

/// The law sc.law with its gains from sc (ftsmc, kulumani_lee, geometric_pd),
/// reset to its initial condition. Domain: a validated scenario.
std::unique_ptr<AttitudeController> makeController(const Scenario& sc);

/// The default gains of the baselines for a spacecraft of inertia J
/// (docs/scenario.md). Both are a linear design about the largest principal
/// moment Jm = lambda_max(J): natural frequency kBaselineOmegaN, damping
/// kBaselineZeta, so that the gains scale with the inertia:
///   geometric-pd:  kR = Jm wn^2, kW = 2 zeta wn Jm
///   kulumani-lee:  kp = Jm wn^2, kv = 2 zeta wn Jm, c = wn / 2 [rad/s],
///                  kd = 0.4 kp / (1 rad), G = diag(0.9, 1, 1.1), alpha = 5,
///                  adaptive = true
/// kulumani-lee's kd c = kp wn / 5: the estimate's integral action is five
/// times slower than the loop.
inline constexpr double kBaselineOmegaN = 0.1;  // [rad/s]
inline constexpr double kBaselineZeta = 1.0;    // [-]
KulumaniLeeConfig defaultKulumaniLeeConfig(const Mat3& inertia_B);
GeometricPdConfig defaultGeometricPdConfig(const Mat3& inertia_B);

}  // namespace keepout
