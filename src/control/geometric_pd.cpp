#include "keepout/control/geometric_pd.hpp"

#include "keepout/control/geometric_error.hpp"

namespace keepout {

ControlOutput GeometricPdController::update(const AttitudeState& x, const AttitudeReference& ref, double t) {
  ControlOutput out;
  ControlDiagnostics& d = out.diag;
  if (!finiteInputs(x, ref, t)) {
    d.status = DomainStatus::NonFinite;
    return out;
  }
  const GeometricPdConfig& c = config_;
  const Mat3 R_DB = ref.R_ND.transpose() * x.R_NB;
  const Vec3& w = x.omega_BN_B;
  const Vec3 e_W = w - R_DB.transpose() * ref.omega_DN_D;
  const GeometricError ge = geometricError(R_DB, Vec3::Ones());  // G = I: A = 1 - cos(theta), e_RA = e_R
  d.tr_Re = ge.tr;
  d.psi = ge.A;
  d.psi_x = ge.A;
  d.e_r = ge.e_RA;
  d.e_w = e_W;
  const Mat3& J = c.inertia_B;
  out.tau_B = -c.kR * ge.e_RA - c.kW * e_W + w.cross(J * w) +
              trackingFeedForward(J, w, R_DB, ref.omega_DN_D, ref.omega_dot_DN_D);
  if (!out.tau_B.allFinite() || !std::isfinite(ge.A)) {
    d.status = DomainStatus::NonFinite;
    out.tau_B.setZero();
  }
  return out;
}

}  // namespace keepout
