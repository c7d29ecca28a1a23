#pragma once
// The controller lifecycle shared by every law: a config struct, reset(),
// and update(state, reference, t) returning the torque and diagnostics.

#include <cmath>
#include <type_traits>

#include "keepout/platform.hpp"
#include "keepout/geometry/so3.hpp"
#include "keepout/potential/potential.hpp"

namespace keepout {

template <typename T>
struct AttitudeStateT {
  Mat3T<T> R_NB = Mat3T<T>::Identity();    // body -> inertial [-]
  Vec3T<T> omega_BN_B = Vec3T<T>::Zero();  // body rate w.r.t. inertial, body frame [rad/s]

  template <typename U>
  AttitudeStateT<U> cast() const {
    return {R_NB.template cast<U>(), omega_BN_B.template cast<U>()};
  }
};
using AttitudeState = AttitudeStateT<double>;

template <typename T>
struct AttitudeReferenceT {
  Mat3T<T> R_ND = Mat3T<T>::Identity();        // desired -> inertial [-]
  Vec3T<T> omega_DN_D = Vec3T<T>::Zero();      // omega_d, desired frame [rad/s]
  Vec3T<T> omega_dot_DN_D = Vec3T<T>::Zero();  // d(omega_d)/dt, desired frame [rad/s^2]

  template <typename U>
  AttitudeReferenceT<U> cast() const {
    return {R_ND.template cast<U>(), omega_DN_D.template cast<U>(), omega_dot_DN_D.template cast<U>()};
  }
};
using AttitudeReference = AttitudeReferenceT<double>;

/// Every coefficient of every Eigen argument is finite. v * 0 is 0 for a
/// finite v and NaN for an infinite or NaN one, so one sum of such products
/// tests them all, without a branch per coefficient. Always inlined: out of
/// line, its arguments went through memory on every step (docs/performance.md).
template <typename... M>
KEEPOUT_ALWAYS_INLINE bool allCoeffsFinite(const M&... m) {
  return (... + (m.array() * typename M::Scalar(0)).sum()) == 0;
}

/// Every input of an update is finite: the state, the reference and the time.
/// A law returns DomainStatus::NonFinite and zero torque otherwise.
template <typename T>
bool finiteInputs(const AttitudeStateT<T>& x, const AttitudeReferenceT<T>& ref, std::type_identity_t<T> t) {
  return allCoeffsFinite(x.R_NB, ref.R_ND, x.omega_BN_B, ref.omega_DN_D, ref.omega_dot_DN_D) && std::isfinite(t);
}

/// Whether a law built with the cones `built` may take `given` from a moving
/// sky (setCones): the same count, each cone's kind and sensor, the same
/// boresights bit for bit, every axis unit-length and finite, every rate
/// finite, and t finite. An InvalidArgument Error naming what differs
/// otherwise. Allocation-free; what every law's setCones checks first.
template <typename T>
Status sameConeShape(const ConeSetT<T>& built, const ConeSetT<T>& given, std::type_identity_t<T> t) {
  if (!std::isfinite(t)) return Error{ErrorCode::InvalidArgument, "setCones: the time must be finite"};
  if (given.size() != built.size())
    return Error{ErrorCode::InvalidArgument, "setCones: the set must hold as many cones as the law was built with"};
  if (given.sensorCount() != built.sensorCount())
    return Error{ErrorCode::InvalidArgument, "setCones: the set must hold the sensors the law was built with"};
  for (int k = 0; k < built.sensorCount(); ++k)
    if (given.boresight(k) != built.boresight(k))
      return Error{ErrorCode::InvalidArgument, "setCones: a sensor's boresight differs from the law's"};
  for (int i = 0; i < built.size(); ++i) {
    const ConeT<T>& g = given[i];
    if (g.kind != built[i].kind || g.sensor != built[i].sensor)
      return Error{ErrorCode::InvalidArgument, "setCones: a cone's kind or sensor differs from the law's"};
    if (!allCoeffsFinite(g.axis, g.axis_rate, g.axis_rate_dot) ||
        !std::isfinite(g.half_angle + g.cos_half + g.log_norm + g.half_angle_rate + g.half_angle_accel))
      return Error{ErrorCode::InvalidArgument, "setCones: a cone's axis, half-angle or rates are not finite"};
  }
  return Status::success();
}

template <typename T>
struct ControlDiagnosticsT {
  DomainStatus status = DomainStatus::Ok;
  int cone = -1;               // offending (or closest) cone, -1 if none
  T tr_Re = T(3);              // tr R_e [-]
  T psi = T(0);                // Psi of the law that ran [-]
  T psi_x = T(0);              // attractive part [-]
  T psi_y = T(0);              // barrier sum [-]
  T rho = T(0);                // barrier radius on |S| [rad/s]
  T rho_dot = T(0);            // d rho / dt along the flow [rad/s^2]
  T gamma = T(0);              // switching gain [N*m]
  T h = T(0);                  // Psi_max - Psi [-]
  Vec3T<T> e_r = Vec3T<T>::Zero();      // attitude error vector [-]
  Vec3T<T> e_w = Vec3T<T>::Zero();      // rate error, body frame [rad/s]
  Vec3T<T> S = Vec3T<T>::Zero();        // sliding variable [rad/s]
  Vec3T<T> e_r_dot = Vec3T<T>::Zero();  // J e_w [1/s]

  template <typename U>
  ControlDiagnosticsT<U> cast() const {
    return {status, cone, static_cast<U>(tr_Re), static_cast<U>(psi), static_cast<U>(psi_x), static_cast<U>(psi_y),
            static_cast<U>(rho), static_cast<U>(rho_dot), static_cast<U>(gamma), static_cast<U>(h),
            e_r.template cast<U>(), e_w.template cast<U>(), S.template cast<U>(), e_r_dot.template cast<U>()};
  }
};
using ControlDiagnostics = ControlDiagnosticsT<double>;

template <typename T>
struct ControlOutputT {
  Vec3T<T> tau_B = Vec3T<T>::Zero();  // commanded torque, body frame [N*m]; zero unless diag.status == Ok
  ControlDiagnosticsT<T> diag;

  template <typename U>
  ControlOutputT<U> cast() const {
    return {tau_B.template cast<U>(), diag.template cast<U>()};
  }
};
using ControlOutput = ControlOutputT<double>;

class AttitudeController {
 public:
  virtual ~AttitudeController() = default;
  /// Clears any internal state (caches, estimates) to the initial condition.
  virtual void reset() = 0;
  /// Torque at time t [s]. Never NaN: a state outside the law's domain
  /// returns tau_B = 0 and diag.status != Ok; a non-finite state, reference
  /// or t gives DomainStatus::NonFinite.
  virtual ControlOutput update(const AttitudeState& x, const AttitudeReference& ref, double t) = 0;
  virtual const char* name() const = 0;
  /// The cones where a moving sky puts them at time t [s] (inertial frame,
  /// ConeSetT::setMotion on a copy of the law's set), used from the next
  /// update on and extrapolated for a later t as docs/theory.md (T35) says.
  /// Refused with the law unchanged (sameConeShape) for a set of another
  /// count, kind, sensor or boresight than the law was built with, or a
  /// non-finite t. geometric-pd, which ignores the cones, accepts any set
  /// and t. Allocation-free, never throws.
  virtual Status setCones(const ConeSet& cones_N, double t) = 0;

  // Optional continuous internal state z (a 3-vector, e.g. an adaptive
  // disturbance estimate) that is part of the simulated state: the simulator
  // integrates dz/dt = internalStateRate(...) together with (R, omega) by
  // the same RK4 step (rk4StepAugmented), evaluating the rate at every stage
  // state and time, and writes z back with setInternalState() before the
  // next update(). update() uses the z held at the control instant.
  virtual bool hasInternalState() const { return false; }
  virtual Vec3 internalState() const { return Vec3::Zero(); }
  virtual void setInternalState(const Vec3& /*z*/) {}
  /// dz/dt at (x, z, ref, t). Never NaN: zero outside the law's domain.
  virtual Vec3 internalStateRate(const AttitudeState& /*x*/, const Vec3& /*z*/, const AttitudeReference& /*ref*/,
                                 double /*t*/) const {
    return Vec3::Zero();
  }
};

/// `controller.scalar = "float"` (docs/precision.md): a law computed in
/// float behind the double interface, as a single-precision flight build
/// runs it. The state, the reference and the time are rounded to float at
/// each call, the config and cones were rounded once when the law was built
/// (its cast<float>()), and the outputs are widened back to double. Law is
/// FtsmcLaw<float>, KulumaniLeeLaw<float> or GeometricPdLaw<float>: reset(),
/// update(), name(), and the internal state when it has one.
template <class Law>
class FloatController final : public AttitudeController {
 public:
  explicit FloatController(const Law& law) : law_(law) {}

  void reset() override { law_.reset(); }
  ControlOutput update(const AttitudeState& x, const AttitudeReference& ref, double t) override {
    return law_.update(x.cast<float>(), ref.cast<float>(), static_cast<float>(t)).template cast<double>();
  }
  const char* name() const override { return law_.name(); }
  /// The cones rounded to float (cast<float>()), as the law's were at construction.
  Status setCones(const ConeSet& cones_N, double t) override {
    return law_.setCones(cones_N.cast<float>(), static_cast<float>(t));
  }

  static constexpr bool kHasState = requires(const Law& l) { l.internalState(); };
  bool hasInternalState() const override { return kHasState; }
  Vec3 internalState() const override {
    if constexpr (kHasState) return law_.internalState().template cast<double>();
    return Vec3::Zero();
  }
  void setInternalState(const Vec3& z) override {
    if constexpr (kHasState) law_.setInternalState(z.cast<float>());
  }
  Vec3 internalStateRate(const AttitudeState& x, const Vec3& /*z*/, const AttitudeReference& ref,
                         double t) const override {
    if constexpr (kHasState)
      return law_.internalStateRate(x.cast<float>(), ref.cast<float>(), static_cast<float>(t)).template cast<double>();
    return Vec3::Zero();
  }

 private:
  Law law_;
};

}  // namespace keepout
