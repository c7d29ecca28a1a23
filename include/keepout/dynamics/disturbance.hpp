#pragma once
// External disturbance torques, body frame: a model of time tau_d(t)
// (none, the paper's, constant, sinusoid) plus, optionally, the gravity-
// gradient torque of a circular orbit, which depends on the attitude too.

#include <numbers>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <optional>

#include "keepout/geometry/so3.hpp"
#include "keepout/limits.hpp"
#include "keepout/tolerances.hpp"

namespace keepout {

enum class DisturbanceKind { None, Paper, Constant, Sinusoid };

/// Gravity gradient on a circular orbit (docs/theory.md, "Gravity gradient"):
///   tau_gg = 3 n^2 r_B x (I r_B),   r_B = R_NB^T r_N(t)               (G1)
/// r_N(t) = cos(n t) r_N(0) + sin(n t) (o_N x r_N(0)) is the nadir, turning
/// about the orbit normal o_N at the mean motion n (mu / r^3 = n^2).
struct GravityGradient {
  double mean_motion = 0.0;               // n [rad/s]
  Vec3 nadir0_N = -Vec3::UnitZ();         // r_N(0), unit, inertial frame [-]
  Vec3 orbit_normal_N = Vec3::UnitY();    // o_N, unit, perpendicular to r_N(0) [-]
  Mat3 inertia_B = Mat3::Zero();          // the mass distribution's inertia (wheels locked) [kg*m^2]

  /// r_N(t) [-]. Domain: finite t [s].
  Vec3 nadirN(double t) const {
    return std::cos(mean_motion * t) * nadir0_N + std::sin(mean_motion * t) * orbit_normal_N.cross(nadir0_N);
  }
  /// (G1) [N*m]. Domain: R_NB a rotation, finite t.
  Vec3 torqueB(double t, const Mat3& R_NB) const {
    const Vec3 r_B = R_NB.transpose() * nadirN(t);
    return 3.0 * mean_motion * mean_motion * r_B.cross(inertia_B * r_B);
  }
  /// (G1) at a given nadir and n^2 instead of the circular model's: the
  /// orbit's own, r_N = -r/|r| and n^2 = mu/|r|^3 at the stage time
  /// (GravityStages) [N*m]. Domain: nadir_N unit, n2 >= 0, R_NB a rotation.
  Vec3 torqueB(const Vec3& nadir_N, double n2, const Mat3& R_NB) const {
    const Vec3 r_B = R_NB.transpose() * nadir_N;
    return 3.0 * n2 * r_B.cross(inertia_B * r_B);
  }
  /// max over unit r of ||3 n^2 r x I r|| = 3 n^2 (I_max - I_min) / 2 [N*m].
  double bound() const {
    const Vec3 e = Eigen::SelfAdjointEigenSolver<Mat3>(inertia_B, Eigen::EigenvaluesOnly).eigenvalues();
    return 1.5 * mean_motion * mean_motion * (e(2) - e(0));
  }
};

/// The gravity gradient's geometry at the three stage times of one RK4
/// step, t, t + h/2 and t + h, from an orbit (the simulator's, when the
/// scenario has [orbit]; docs/theory.md, G1): the nadir -r/|r| and
/// n^2 = mu/|r|^3 at r(t) of each stage, in place of the circular model's.
struct GravityStages {
  std::array<Vec3, 3> nadir_N{};  // unit, by stage [-]
  std::array<double, 3> n2{};     // mu/|r|^3, by stage [rad^2/s^2]
};

/// The time model's torque tau_d at the three stage times of one RK4 step,
/// t, t + h/2 and t + h [N*m], body frame.
struct StageTorques {
  Vec3 start = Vec3::Zero();
  Vec3 mid = Vec3::Zero();
  Vec3 end = Vec3::Zero();
};

struct Disturbance {
  DisturbanceKind kind = DisturbanceKind::None;
  Vec3 vector = Vec3::Zero();     // constant: tau_d [N*m]
  Vec3 amplitude = Vec3::Zero();  // sinusoid: a_k [N*m]
  Vec3 frequency = Vec3::Zero();  // sinusoid: w_k [rad/s]
  Vec3 phase = Vec3::Zero();      // sinusoid: phi_k [rad]
  std::optional<GravityGradient> gravity_gradient;  // added to the model's torque when set

  static Disturbance none() { return {}; }
  /// 0.5 [sin(pi t/5), cos(pi t/10), sin(pi t/20)] N*m, the paper's Sec. V model.
  static Disturbance paper() { Disturbance d; d.kind = DisturbanceKind::Paper; return d; }
  static Disturbance constant(const Vec3& tau) { Disturbance d; d.kind = DisturbanceKind::Constant; d.vector = tau; return d; }
  /// tau_d,k = a_k sin(w_k t + phi_k).
  static Disturbance sinusoid(const Vec3& a, const Vec3& w, const Vec3& phi) {
    Disturbance d;
    d.kind = DisturbanceKind::Sinusoid;
    d.amplitude = a;
    d.frequency = w;
    d.phase = phi;
    return d;
  }

  /// Whether the torque depends on the attitude (the gravity gradient).
  bool attitudeDependent() const { return gravity_gradient.has_value(); }

  /// The whole disturbance at t and attitude R_NB [N*m], body frame.
  /// Domain: finite t [s], R_NB a rotation.
  Vec3 at(double t, const Mat3& R_NB) const {
    return gravity_gradient ? Vec3(at(t) + gravity_gradient->torqueB(t, R_NB)) : at(t);
  }

  /// The model's torque of time alone, tau_d(t) [N*m], body frame (the
  /// whole disturbance unless attitudeDependent()). Domain: finite t [s].
  Vec3 at(double t) const {
    switch (kind) {
      case DisturbanceKind::None: return Vec3::Zero();
      case DisturbanceKind::Paper:
        return 0.5 * Vec3(std::sin(std::numbers::pi * t / 5.0), std::cos(std::numbers::pi * t / 10.0), std::sin(std::numbers::pi * t / 20.0));
      case DisturbanceKind::Constant: return vector;
      case DisturbanceKind::Sinusoid:
        return Vec3(amplitude.x() * std::sin(frequency.x() * t + phase.x()),
                    amplitude.y() * std::sin(frequency.y() * t + phase.y()),
                    amplitude.z() * std::sin(frequency.z() * t + phase.z()));
    }
    return Vec3::Zero();
  }

  /// at(t), at(t + h/2) and at(t + h), each evaluated directly (the
  /// reference that DisturbanceSampler reproduces). Domain: finite t, h.
  StageTorques stages(double t, double h) const { return {at(t), at(t + 0.5 * h), at(t + h)}; }

  /// A bound valid for every t and attitude: the norm of the per-axis
  /// amplitudes, plus the gravity gradient's bound [N*m].
  double amplitudeBound() const { return modelBound() + (gravity_gradient ? gravity_gradient->bound() : 0.0); }

  /// The time model's part of amplitudeBound() [N*m].
  double modelBound() const {
    switch (kind) {
      case DisturbanceKind::None: return 0.0;
      case DisturbanceKind::Paper: return 0.5 * std::sqrt(3.0);
      case DisturbanceKind::Constant: return vector.norm();
      case DisturbanceKind::Sinusoid: return amplitude.norm();
    }
    return 0.0;
  }

  /// The sampling step that resolves the model's peak [s]: 1000 samples in
  /// the shortest period of its sinusoids, so that each component's peak is
  /// sampled to 1 - cos(pi/1000) = 4.9e-6 relative. Infinite when the model
  /// has no period (none, constant, zero frequencies).
  double peakResolutionStep() const {
    double w_max = 0.0;  // [rad/s]
    if (kind == DisturbanceKind::Paper) w_max = std::numbers::pi / 5.0;
    if (kind == DisturbanceKind::Sinusoid)
      for (int k = 0; k < 3; ++k)
        if (amplitude[k] != 0.0) w_max = std::max(w_max, std::abs(frequency[k]));
    return w_max > 0.0 ? 2.0 * std::numbers::pi / (1000.0 * w_max) : std::numeric_limits<double>::infinity();
  }

  /// sup ||tau_d(t)|| over [0, t_end], sampled every dt, plus the gravity
  /// gradient's bound (its worst attitude) [N*m]. This is the "true bound"
  /// the scenario check compares tau_bar_d against. Beyond
  /// limits::kMaxBoundSamples samples it is amplitudeBound(), the analytic
  /// bound, which is never below the sampled peak. Domain: t_end >= 0, dt > 0.
  double sampledBound(double t_end, double dt) const {
    const double gg = gravity_gradient ? gravity_gradient->bound() : 0.0;
    if (kind == DisturbanceKind::None) return gg;
    if (kind == DisturbanceKind::Constant) return vector.norm() + gg;
    const double samples = std::isinf(dt) ? 1.0 : std::ceil(t_end / dt);  // compared before the cast, which overflows past 9e18
    if (!(samples <= limits::kMaxBoundSamples)) return amplitudeBound();
    double best = 0.0;
    const long n = static_cast<long>(samples);
    for (long k = 0; k <= n; ++k) best = std::max(best, at(std::min(k * dt, t_end)).norm());
    return best + gg;
  }

  const char* name() const {
    switch (kind) {
      case DisturbanceKind::None: return gravity_gradient ? "gravity_gradient" : "none";
      case DisturbanceKind::Paper: return "paper";
      case DisturbanceKind::Constant: return "constant";
      case DisturbanceKind::Sinusoid: return "sinusoid";
    }
    return "none";
  }
};

/// Disturbance::stages for steps of one length h, with one sincos per
/// sinusoid per step instead of three sin (docs/performance.md): the
/// mid and end values are the start's angle turned by the step's constant
/// angles w h/2 and w h, whose sines and cosines are computed here once.
///   sin(th + d) = sin th cos d + cos th sin d,  cos(th + d) = cos th cos d - sin th sin d
/// The paper's model [sin 4x, cos 2x, sin x] / 2, x = pi t / 20, takes one
/// sincos of x per stage time through the double angles:
///   sin 2x = 2 sin x cos x, cos 2x = (cos x - sin x)(cos x + sin x), sin 4x = 2 sin 2x cos 2x.
/// Each value of at() is within a few ulp of its argument's rounding of the
/// direct evaluation; next() carries the start angles from step to step
/// (tests/test_dynamics.cpp). Domain: finite h; finite t at each call.
class DisturbanceSampler {
 public:
  DisturbanceSampler(const Disturbance& d, double h) : d_(d) {
    if (d.kind == DisturbanceKind::Paper) {
      const double dx = std::numbers::pi * h / 40.0;  // x advances by pi (h/2) / 20 per half step
      half_ = Turn{Vec3::Constant(std::cos(dx)), Vec3::Constant(std::sin(dx))};
      full_ = Turn{Vec3::Constant(std::cos(2.0 * dx)), Vec3::Constant(std::sin(2.0 * dx))};
    } else if (d.kind == DisturbanceKind::Sinusoid) {
      for (int k = 0; k < 3; ++k) {
        half_.c[k] = std::cos(0.5 * h * d.frequency[k]);
        half_.s[k] = std::sin(0.5 * h * d.frequency[k]);
        full_.c[k] = std::cos(h * d.frequency[k]);
        full_.s[k] = std::sin(h * d.frequency[k]);
      }
    }
  }

  /// The model's torque at t, t + h/2 and t + h [N*m].
  StageTorques at(double t) const {
    Angles a = anglesAt(t);
    return fromAngles(a);
  }

  /// at(t) for a run's RK4 steps taken in order, t = t_0, t_0 + h, ...
  /// [s]: each step's start angles are the last step's end angles, which
  /// at() has already turned, so a step takes no sine or cosine. Every
  /// tol::kDisturbanceAnchorSteps-th call takes them from t itself, so
  /// the rounding of the turns cannot build up past that many steps
  /// (tests/test_dynamics.cpp, docs/performance.md).
  StageTorques next(double t) {
    if (since_anchor_ == 0) angles_ = anglesAt(t);
    if (++since_anchor_ == tol::kDisturbanceAnchorSteps) since_anchor_ = 0;
    return fromAngles(angles_);
  }

 private:
  struct Turn {
    Vec3 c = Vec3::Ones();  // cos of the step's angle, per component [-]
    Vec3 s = Vec3::Zero();  // sin [-]
  };
  // The sines and cosines of the model's angles at a stage time (the
  // paper's model uses component 0, x = pi t / 20).
  struct Angles {
    Vec3 s = Vec3::Zero();
    Vec3 c = Vec3::Ones();
  };
  // 0.5 [sin 4x, cos 2x, sin x] from sin x and cos x.
  static Vec3 paper(double s, double c) {
    const double s2 = 2.0 * s * c, c2 = (c - s) * (c + s);
    return 0.5 * Vec3(2.0 * s2 * c2, c2, s);
  }

  Angles anglesAt(double t) const {
    Angles a;
    if (d_.kind == DisturbanceKind::Paper) {
      const double x = std::numbers::pi * t / 20.0;
      a.s[0] = std::sin(x);
      a.c[0] = std::cos(x);
    } else if (d_.kind == DisturbanceKind::Sinusoid) {
      for (int k = 0; k < 3; ++k) {
        const double th = d_.frequency[k] * t + d_.phase[k];
        a.s[k] = std::sin(th);
        a.c[k] = std::cos(th);
      }
    }
    return a;
  }

  // The three stage torques from the start angles a, which are then
  // turned to the step's end (the next step's start).
  StageTorques fromAngles(Angles& a) const {
    switch (d_.kind) {
      case DisturbanceKind::None: return {};
      case DisturbanceKind::Constant: return {d_.vector, d_.vector, d_.vector};
      case DisturbanceKind::Paper: {
        const double s = a.s[0], c = a.c[0];
        a.s[0] = s * full_.c[0] + c * full_.s[0];
        a.c[0] = c * full_.c[0] - s * full_.s[0];
        return {paper(s, c), paper(s * half_.c[0] + c * half_.s[0], c * half_.c[0] - s * half_.s[0]),
                paper(a.s[0], a.c[0])};
      }
      case DisturbanceKind::Sinusoid: {
        StageTorques out;
        for (int k = 0; k < 3; ++k) {
          const double s = a.s[k], c = a.c[k];
          a.s[k] = s * full_.c[k] + c * full_.s[k];
          a.c[k] = c * full_.c[k] - s * full_.s[k];
          out.start[k] = d_.amplitude[k] * s;
          out.mid[k] = d_.amplitude[k] * (s * half_.c[k] + c * half_.s[k]);
          out.end[k] = d_.amplitude[k] * a.s[k];
        }
        return out;
      }
    }
    return {};
  }

  Disturbance d_;
  Turn half_, full_;
  Angles angles_;        // next()'s start angles
  int since_anchor_ = 0;  // next()'s calls since its last anchor
};

}  // namespace keepout
