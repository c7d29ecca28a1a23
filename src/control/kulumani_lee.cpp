#include "keepout/control/kulumani_lee.hpp"

#include <cmath>
#include <limits>

#include "keepout/control/geometric_error.hpp"

namespace keepout {

template <typename T>
KulumaniLeeEvalT<T> evaluateKulumaniLee(const std::type_identity_t<Mat3T<T>>& R_NB,
                                        const std::type_identity_t<Mat3T<T>>& R_ND,
                                        const std::type_identity_t<ConeSetT<T>>& cones_N,
                                        const std::type_identity_t<Vec3T<T>>& G, std::type_identity_t<T> alpha) {
  using Vec = Vec3T<T>;
  KulumaniLeeEvalT<T> out;
  const Mat3T<T> R_DB = R_ND.transpose() * R_NB;
  const GeometricErrorT<T> ge = geometricError<T>(R_DB, G);
  out.tr_Re = ge.tr;
  out.A = ge.A;
  out.e_RA = ge.e_RA;
  if (!std::isfinite(ge.A) || !ge.e_RA.allFinite()) {
    out.status = DomainStatus::NonFinite;
    return out;
  }
  T smallest = std::numeric_limits<T>::infinity();
  for (int i = 0; i < cones_N.size(); ++i) {
    const ConeT<T>& cone = cones_N[i];
    const Vec& r = cone.g;  // the cone's sensor boresight
    const Vec v_B = R_NB.transpose() * cone.axis;  // R^T v_i
    const T m = cone.cos_half - v_B.dot(r);        // = cos theta_i - v_i^T R r
    if (m < smallest) {
      smallest = m;
      out.worst_cone = i;
    }
    if (!(m > tol::Precision<T>::kMinMargin)) {
      out.status = std::isfinite(m) ? DomainStatus::InsideCone : DomainStatus::NonFinite;
      out.worst_cone = i;
      return out;
    }
    // B_i = -(ln m_i - ln(1 + cos theta_i)) / alpha
    out.B -= (std::log(m) - cone.log_norm) / alpha;
    out.e_RB += r.cross(v_B) / (alpha * m);
  }
  out.psi = out.A * (T(1) + out.B);
  out.e_R = (T(1) + out.B) * out.e_RA + out.A * out.e_RB;
  return out;
}

template <typename T>
ControlOutputT<T> KulumaniLeeLaw<T>::update(const AttitudeStateT<T>& x, const AttitudeReferenceT<T>& ref, T t) const {
  using Vec = Vec3T<T>;
  ControlOutputT<T> out;
  ControlDiagnosticsT<T>& d = out.diag;
  if (!finiteInputs(x, ref, t) || !delta_hat_.allFinite()) {
    d.status = DomainStatus::NonFinite;
    return out;
  }
  const KulumaniLeeConfigT<T>& c = config_;
  const Mat3T<T> R_DB = ref.R_ND.transpose() * x.R_NB;
  const Vec wd_B = R_DB.transpose() * ref.omega_DN_D;
  const Vec& w = x.omega_BN_B;
  const Vec e_W = w - wd_B;
  d.e_w = e_W;
  const KulumaniLeeEvalT<T> ev = evaluateKulumaniLee<T>(x.R_NB, ref.R_ND, conesAt(t), c.G, c.alpha);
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
  const Mat3T<T>& J = c.inertia_B;
  out.tau_B = -c.kp * ev.e_R - c.kv * e_W + w.cross(J * w) +
              trackingFeedForward<T>(J, w, R_DB, ref.omega_DN_D, ref.omega_dot_DN_D);
  if (c.adaptive) out.tau_B -= delta_hat_;
  if (!out.tau_B.allFinite()) {
    d.status = DomainStatus::NonFinite;
    out.tau_B.setZero();
  }
  return out;
}

template <typename T>
Vec3T<T> KulumaniLeeLaw<T>::internalStateRate(const AttitudeStateT<T>& x, const AttitudeReferenceT<T>& ref,
                                              T t) const {
  if (!finiteInputs(x, ref, t)) return Vec3T<T>::Zero();
  const KulumaniLeeEvalT<T> ev = evaluateKulumaniLee<T>(x.R_NB, ref.R_ND, conesAt(t), config_.G, config_.alpha);
  if (ev.status != DomainStatus::Ok) return Vec3T<T>::Zero();
  const Mat3T<T> R_DB = ref.R_ND.transpose() * x.R_NB;
  const Vec3T<T> e_W = x.omega_BN_B - R_DB.transpose() * ref.omega_DN_D;
  const Vec3T<T> rate = config_.kd * (e_W + config_.c * ev.e_R);
  return rate.allFinite() ? rate : Vec3T<T>::Zero();
}

// The two scalars of the control path (docs/precision.md).
template class KulumaniLeeLaw<double>;
template class KulumaniLeeLaw<float>;
template KulumaniLeeEvalT<double> evaluateKulumaniLee<double>(const Mat3&, const Mat3&, const ConeSet&, const Vec3&,
                                                              double);
template KulumaniLeeEvalT<float> evaluateKulumaniLee<float>(const Mat3T<float>&, const Mat3T<float>&,
                                                            const ConeSetT<float>&, const Vec3T<float>&, float);

}  // namespace keepout
