#include "keepout/control/geometric_pd.hpp"

#include "keepout/control/geometric_error.hpp"

namespace keepout {

template <typename T>
ControlOutputT<T> GeometricPdLaw<T>::update(const AttitudeStateT<T>& x, const AttitudeReferenceT<T>& ref, T t) const {
  ControlOutputT<T> out;
  ControlDiagnosticsT<T>& d = out.diag;
  if (!finiteInputs(x, ref, t)) {
    d.status = DomainStatus::NonFinite;
    return out;
  }
  const GeometricPdConfigT<T>& c = config_;
  const Mat3T<T> R_DB = ref.R_ND.transpose() * x.R_NB;
  const Vec3T<T>& w = x.omega_BN_B;
  const Vec3T<T> e_W = w - R_DB.transpose() * ref.omega_DN_D;
  const GeometricErrorT<T> ge = geometricError<T>(R_DB, Vec3T<T>::Ones());  // G = I: A = 1 - cos(theta), e_RA = e_R
  d.tr_Re = ge.tr;
  d.psi = ge.A;
  d.psi_x = ge.A;
  d.e_r = ge.e_RA;
  d.e_w = e_W;
  const Mat3T<T>& J = c.inertia_B;
  out.tau_B = -c.kR * ge.e_RA - c.kW * e_W + w.cross(J * w) +
              trackingFeedForward<T>(J, w, R_DB, ref.omega_DN_D, ref.omega_dot_DN_D);
  if (!out.tau_B.allFinite() || !std::isfinite(ge.A)) {
    d.status = DomainStatus::NonFinite;
    out.tau_B.setZero();
  }
  return out;
}

// The two scalars of the control path (docs/precision.md).
template class GeometricPdLaw<double>;
template class GeometricPdLaw<float>;

}  // namespace keepout
