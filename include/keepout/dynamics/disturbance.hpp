#pragma once
// External disturbance torques tau_d(t), body frame.

#include <cmath>

#include "keepout/geometry/so3.hpp"

namespace keepout {

enum class DisturbanceKind { None, Paper, Constant, Sinusoid };

struct Disturbance {
  DisturbanceKind kind = DisturbanceKind::None;
  Vec3 vector = Vec3::Zero();     // constant: tau_d [N*m]
  Vec3 amplitude = Vec3::Zero();  // sinusoid: a_k [N*m]
  Vec3 frequency = Vec3::Zero();  // sinusoid: w_k [rad/s]
  Vec3 phase = Vec3::Zero();      // sinusoid: phi_k [rad]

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

  /// tau_d(t) [N*m], body frame. Domain: finite t [s].
  Vec3 at(double t) const {
    switch (kind) {
      case DisturbanceKind::None: return Vec3::Zero();
      case DisturbanceKind::Paper:
        return 0.5 * Vec3(std::sin(M_PI * t / 5.0), std::cos(M_PI * t / 10.0), std::sin(M_PI * t / 20.0));
      case DisturbanceKind::Constant: return vector;
      case DisturbanceKind::Sinusoid:
        return Vec3(amplitude.x() * std::sin(frequency.x() * t + phase.x()),
                    amplitude.y() * std::sin(frequency.y() * t + phase.y()),
                    amplitude.z() * std::sin(frequency.z() * t + phase.z()));
    }
    return Vec3::Zero();
  }

  /// A bound valid for every t: the norm of the per-axis amplitudes [N*m].
  double amplitudeBound() const {
    switch (kind) {
      case DisturbanceKind::None: return 0.0;
      case DisturbanceKind::Paper: return 0.5 * std::sqrt(3.0);
      case DisturbanceKind::Constant: return vector.norm();
      case DisturbanceKind::Sinusoid: return amplitude.norm();
    }
    return 0.0;
  }

  /// sup ||tau_d(t)|| over [0, t_end], sampled every dt [N*m]. This is the
  /// "true bound" the scenario check compares tau_bar_d against.
  double sampledBound(double t_end, double dt) const {
    if (kind == DisturbanceKind::None) return 0.0;
    if (kind == DisturbanceKind::Constant) return vector.norm();
    double best = 0.0;
    const long n = static_cast<long>(std::ceil(t_end / dt));
    for (long k = 0; k <= n; ++k) best = std::max(best, at(std::min(k * dt, t_end)).norm());
    return best;
  }

  const char* name() const {
    switch (kind) {
      case DisturbanceKind::None: return "none";
      case DisturbanceKind::Paper: return "paper";
      case DisturbanceKind::Constant: return "constant";
      case DisturbanceKind::Sinusoid: return "sinusoid";
    }
    return "none";
  }
};

}  // namespace keepout
