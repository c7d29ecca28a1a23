#pragma once
// The one controller factory: a law's kind and gains (ControllerSpec) to a
// running AttitudeController. The simulator, `compare`, the campaigns and
// Python's evaluate all build their law here, so a law evaluates the same
// everywhere. Nothing here knows a scenario file.

#include <memory>
#include <string_view>

#include "keepout/control/ftsmc.hpp"
#include "keepout/control/geometric_pd.hpp"
#include "keepout/control/kulumani_lee.hpp"

namespace keepout {

/// Laws selectable by `controller.law`.
enum class LawKind { Ftsmc, FtsmcUnconstrained, FtsmcTracking, KulumaniLee, GeometricPd };
/// Every LawKind, in the order the docs list them.
inline constexpr LawKind kAllLaws[] = {LawKind::Ftsmc, LawKind::FtsmcUnconstrained, LawKind::FtsmcTracking,
                                       LawKind::KulumaniLee, LawKind::GeometricPd};
/// The law's `controller.law` spelling.
const char* toString(LawKind k);
/// The law named s (as toString spells it); false if there is none.
bool lawFromString(std::string_view s, LawKind& out);

/// The scalar the law computes in (`controller.scalar`, docs/precision.md).
enum class ScalarKind { Double, Float };

/// Which law runs, with the gains of every law. Only the selected law's
/// config is used; the others keep their defaults so a `--set` can switch.
struct ControllerSpec {
  LawKind law = LawKind::Ftsmc;
  ScalarKind scalar = ScalarKind::Double;  // Float: the law in float behind FloatController
  FtsmcConfig ftsmc;                  // ftsmc, ftsmc-unconstrained, ftsmc-tracking
  bool lambda_auto = true;            // ftsmc.lambda = autoLambda(lambda_smallest)
  double lambda_smallest = 0.0;       // smallest lambda with |S(0)| <= rho(0) [1/s]
  KulumaniLeeConfig kulumani_lee;     // kulumani-lee
  GeometricPdConfig geometric_pd;     // geometric-pd
};

/// The ftsmc config that law runs: f with constrained set for ftsmc and
/// ftsmc-tracking, and tracking for ftsmc-tracking (both false for the other
/// laws). The loader and makeController both use it, so the flags always
/// follow the law.
FtsmcConfig withFtsmcVariant(FtsmcConfig f, LawKind law);

/// The law spec.law with its gains, reset to its initial condition, in
/// spec.scalar. cones_N: the keep-out cones in the inertial frame (unused by
/// geometric-pd). Exhaustive over LawKind; an InvalidArgument Error for a
/// value outside it. (It allocates the law: the one function of the control
/// layer that does, called once per run, never on the control path.)
Result<std::unique_ptr<AttitudeController>> makeController(const ControllerSpec& spec, const ConeSet& cones_N);

/// Sets spec.lambda_smallest for the start (x0, ref0) and, when
/// spec.lambda_auto, spec.ftsmc.lambda = autoLambda(lambda_smallest).
/// Domain: x0 admissible for cones_N, Psi(R_e(0)) < psi_max; outside it an
/// InvalidArgument Error saying what to change, spec unchanged.
Status resolveAutoLambda(ControllerSpec& spec, const ConeSet& cones_N, const AttitudeState& x0,
                         const AttitudeReference& ref0);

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
