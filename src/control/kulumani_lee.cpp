#include "keepout/control/kulumani_lee.hpp"

#include <cmath>

#include "keepout/control/geometric_error.hpp"

namespace keepout {

KulumaniLeeEval evaluateKulumaniLee(const Mat3& R_NB, const Mat3& R_ND, const ConeSet& cones_N, const Vec3& G,
                                    double alpha) {
  KulumaniLeeEval out;
  const Mat3 R_DB = R_ND.transpose() * R_NB;
  const GeometricError ge = geometricError(R_DB, G);
  out.tr_Re = ge.tr;
  out.A = ge.A;
  out.e_RA = ge.e_RA;
  if (!std::isfinite(ge.A) || !ge.e_RA.allFinite()) {
    out.status = DomainStatus::NonFinite;
    return out;
  }
  const Vec3& r = cones_N.boresight();
  double smallest = INFINITY;
  for (int i = 0; i < cones_N.size(); ++i) {
    const Cone& cone = cones_N[i];
    const Vec3 v_B = R_NB.transpose() * cone.axis;  // R^T v_i
    const double m = cone.cos_half - v_B.dot(r);   // = cos theta_i - v_i^T R r
    if (m < smallest) {
      smallest = m;
      out.worst_cone = i;
    }
    if (!(m > tol::kMinMargin)) {
      out.status = std::isfinite(m) ? DomainStatus::InsideCone : DomainStatus::NonFinite;
      out.worst_cone = i;
      return out;
    }
    // B_i = -(ln m_i - ln(1 + cos theta_i)) / alpha
    out.B -= (std::log(m) - cone.log_norm) / alpha;
    out.e_RB += r.cross(v_B) / (alpha * m);
  }
  out.psi = out.A * (1.0 + out.B);
  out.e_R = (1.0 + out.B) * out.e_RA + out.A * out.e_RB;
  return out;
}

KulumaniLeeController::KulumaniLeeController(const KulumaniLeeConfig& config, const ConeSet& cones_N)
    : config_(config), cones_N_(cones_N) {}

ControlOutput KulumaniLeeController::update(const AttitudeState& x, const AttitudeReference& ref, double t) {
  ControlOutput out;
  ControlDiagnostics& d = out.diag;
  if (!finiteInputs(x, ref, t) || !delta_hat_.allFinite()) {
    d.status = DomainStatus::NonFinite;
    return out;
  }
  const KulumaniLeeConfig& c = config_;
  const Mat3 R_DB = ref.R_ND.transpose() * x.R_NB;
  const Vec3 wd_B = R_DB.transpose() * ref.omega_DN_D;
  const Vec3& w = x.omega_BN_B;
  const Vec3 e_W = w - wd_B;
  d.e_w = e_W;
  const KulumaniLeeEval ev = evaluateKulumaniLee(x.R_NB, ref.R_ND, cones_N_, c.G, c.alpha);
  d.tr_Re = ev.tr_Re;
  d.cone = ev.worst_cone;
  d.psi_x = ev.A;
  d.psi_y = -ev.B;
  d.psi = ev.psi;
  d.e_r = ev.e_R;
  if (ev.status != DomainStatus::Ok) {
    d.status = ev.status;
    return out;
  }
  d.S = e_W + c.c * ev.e_R;
  const Mat3& J = c.inertia_B;
  out.tau_B = -c.kp * ev.e_R - c.kv * e_W + w.cross(J * w) +
              trackingFeedForward(J, w, R_DB, ref.omega_DN_D, ref.omega_dot_DN_D);
  if (c.adaptive) out.tau_B -= delta_hat_;
  if (!out.tau_B.allFinite()) {
    d.status = DomainStatus::NonFinite;
    out.tau_B.setZero();
  }
  return out;
}

Vec3 KulumaniLeeController::internalStateRate(const AttitudeState& x, const Vec3& /*z*/, const AttitudeReference& ref,
                                              double t) const {
  if (!finiteInputs(x, ref, t)) return Vec3::Zero();
  const KulumaniLeeEval ev = evaluateKulumaniLee(x.R_NB, ref.R_ND, cones_N_, config_.G, config_.alpha);
  if (ev.status != DomainStatus::Ok) return Vec3::Zero();
  const Mat3 R_DB = ref.R_ND.transpose() * x.R_NB;
  const Vec3 e_W = x.omega_BN_B - R_DB.transpose() * ref.omega_DN_D;
  const Vec3 rate = config_.kd * (e_W + config_.c * ev.e_R);
  return rate.allFinite() ? rate : Vec3::Zero();
}

}  // namespace keepout
