#pragma once
// Pointing constraints: a body boresight g_i (one of the spacecraft's
// sensors) and an inertial axis y'_i with a half-angle theta_i.
//   keep-out: g_i must stay outside the cone (paper, Sec. II-C, set O_i);
//   keep-in:  g_i must stay inside it (docs/constraints.md, C1).
// A keep-in zone (y, theta) is stored as the keep-out cone (-y, pi - theta):
// angle(g, y) < theta exactly when angle(g, -y) > pi - theta, and the margin
// cos(pi - theta) - (-y).b = y.b - cos(theta) is the keep-in margin itself.
// So the potential, the laws, the safety filter and every margin treat both
// kinds with the keep-out formulas (docs/constraints.md, C2).

#include <numbers>
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

#include "keepout/geometry/so3.hpp"
#include "keepout/result.hpp"

namespace keepout {

/// Most constraints a ConeSet holds. Fixed so that the control path never
/// allocates; scenario validation rejects files with more.
inline constexpr int kMaxCones = 16;
/// Most sensors (boresights) a ConeSet holds.
inline constexpr int kMaxSensors = 8;

/// Which side of the cone the boresight must stay on.
enum class ConstraintKind { KeepOut = 0, KeepIn = 1 };

inline const char* toString(ConstraintKind k) { return k == ConstraintKind::KeepIn ? "keep_in" : "keep_out"; }

template <typename T>
struct ConeT {
  // The keep-out form (for a keep-in zone, its mirror: see the file's head).
  Vec3T<T> axis = Vec3T<T>::Zero();  // unit axis y'_i, inertial frame (or desired frame after inFrame) [-]
  T half_angle = T(0);   // theta_i [rad]
  T cos_half = T(1);     // cos(theta_i) [-]
  T log_norm = T(0);     // ln(1 + cos theta_i), the barrier's normaliser [-]
  Vec3T<T> g = Vec3T<T>::UnitX();  // the constrained boresight g_i, body frame, unit (set by ConeSetT::add) [-]
  int sensor = 0;                  // index of g_i among the set's sensors
  ConstraintKind kind = ConstraintKind::KeepOut;
  T zone_half_angle = T(0);  // the half-angle as stated: theta_i, or a keep-in zone's own [rad]
  // The axis turns at this constant angular velocity: y'_i(t) = exp(t w^) y'_i(0),
  // in the axis's frame (inertial; the desired frame after inFrame) [rad/s].
  Vec3T<T> axis_rate = Vec3T<T>::Zero();
  // The rest of the cone's motion at the instant its axis and half-angle
  // hold (a sky cone: ConeSetT::setMotion each control period; zero for a
  // fixed cone and for a constantly turning axis). In the keep-out form:
  // a keep-in zone's half-angle rates are minus its own.
  Vec3T<T> axis_rate_dot = Vec3T<T>::Zero();  // d(axis_rate)/dt [rad/s^2]
  T half_angle_rate = T(0);                   // d theta_i / dt [rad/s]
  T half_angle_accel = T(0);                  // d^2 theta_i / dt^2 [rad/s^2]

  /// A keep-out cone. Domain: axis finite and non-zero (normalised here),
  /// half_angle in (0, pi); an InvalidArgument Error outside it. (double
  /// only: a float cone is the cast of a double one, whose cosine and
  /// logarithm are then exact.)
  static Result<ConeT> fromAxisAngle(const Vec3& axis, double half_angle_rad) {
    const Status domain = checkDomain(axis, half_angle_rad);
    if (!domain) return domain.error();
    const double n = axis.norm();
    ConeT c;
    c.axis = axis / n;
    c.half_angle = half_angle_rad;
    c.zone_half_angle = half_angle_rad;
    c.cos_half = std::cos(half_angle_rad);
    c.log_norm = std::log1p(c.cos_half);
    return c;
  }

  /// A keep-in zone: the boresight must stay within half_angle_rad of axis.
  /// Stored as its mirror, the keep-out cone (-axis, pi - half_angle_rad);
  /// cos_half = -cos(theta) and log_norm = ln(1 - cos theta) = ln(2 sin^2(theta/2))
  /// are formed from theta itself, so a narrow zone keeps its precision.
  /// Domain and refusals as fromAxisAngle.
  static Result<ConeT> keepIn(const Vec3& axis, double half_angle_rad) {
    const Status domain = checkDomain(axis, half_angle_rad);
    if (!domain) return domain.error();
    const double n = axis.norm();
    ConeT c;
    c.axis = -axis / n;
    c.half_angle = std::numbers::pi - half_angle_rad;
    c.zone_half_angle = half_angle_rad;
    c.cos_half = -std::cos(half_angle_rad);
    const double sh = std::sin(0.5 * half_angle_rad);
    c.log_norm = std::log(2.0 * sh * sh);
    c.kind = ConstraintKind::KeepIn;
    return c;
  }

  /// The zone as a user states it: the axis the boresight must stay away
  /// from (keep-out) or near (keep-in) [-], and that half-angle [rad].
  Vec3T<T> zoneAxis() const { return kind == ConstraintKind::KeepIn ? Vec3T<T>(-axis) : axis; }
  T zoneHalfAngle() const { return zone_half_angle; }

  /// The cone in scalar U, each field rounded from this one.
  template <typename U>
  ConeT<U> cast() const {
    ConeT<U> c;
    c.axis = axis.template cast<U>();
    c.half_angle = static_cast<U>(half_angle);
    c.cos_half = static_cast<U>(cos_half);
    c.log_norm = static_cast<U>(log_norm);
    c.zone_half_angle = static_cast<U>(zone_half_angle);
    c.g = g.template cast<U>();
    c.sensor = sensor;
    c.kind = kind;
    c.axis_rate = axis_rate.template cast<U>();
    c.axis_rate_dot = axis_rate_dot.template cast<U>();
    c.half_angle_rate = static_cast<U>(half_angle_rate);
    c.half_angle_accel = static_cast<U>(half_angle_accel);
    return c;
  }

  /// The axis at time t [s] of a turning axis: exp(t w^) axis, by
  /// Rodrigues' formula (the axis itself when w = 0).
  Vec3T<T> axisAt(T t) const {
    const T rate = axis_rate.norm();
    const T angle = rate * t;  // [rad]
    if (!(angle != T(0))) return axis;
    const Vec3T<T> k = axis_rate / rate;
    const T c = std::cos(angle), s = std::sin(angle);
    return c * axis + s * k.cross(axis) + ((T(1) - c) * k.dot(axis)) * k;
  }

 private:
  static Status checkDomain(const Vec3& axis, double half_angle_rad) {
    const double n = axis.norm();
    if (!std::isfinite(n) || n == 0.0) return Error{ErrorCode::InvalidArgument, "cone axis must be finite and non-zero"};
    if (!(half_angle_rad > 0.0 && half_angle_rad < std::numbers::pi))
      return Error{ErrorCode::InvalidArgument, "cone half-angle must be in (0, pi) rad"};
    return Status::success();
  }
};
using Cone = ConeT<double>;

/// A constraint where it is at one instant, as a moving sky gives it: the
/// zone as the user states it (a keep-in zone's own axis and half-angle),
/// with its rates (docs/sky.md, "Integration"; docs/constraints.md, C7).
template <typename T>
struct ConeMotionT {
  Vec3T<T> axis = Vec3T<T>::UnitX();          // unit axis y'_i, inertial [-]
  Vec3T<T> axis_rate = Vec3T<T>::Zero();      // w_i, d y'_i/dt = w_i x y'_i (y'_i x dy'_i/dt for a body) [rad/s]
  Vec3T<T> axis_rate_dot = Vec3T<T>::Zero();  // d w_i / dt (y'_i x d^2 y'_i/dt^2 for a body) [rad/s^2]
  T half_angle = T(0);                        // theta_i as stated [rad]
  T half_angle_rate = T(0);                   // [rad/s]
  T half_angle_accel = T(0);                  // [rad/s^2]
};
using ConeMotion = ConeMotionT<double>;

/// A pair of cones on one sensor whose closures intersect, in their
/// keep-out forms (Assumption 3 fails, ERRATA E9; docs/constraints.md, C4).
struct ConeOverlap {
  int i = -1, j = -1;           // cone indices (0-based)
  double separation = 0.0;      // angle between the axes [rad]
  double half_angle_sum = 0.0;  // theta_i + theta_j [rad]
};

/// Up to kMaxCones constraints on up to kMaxSensors body boresights. Each
/// cone carries a copy of its boresight (ConeT::g), so the control path
/// reads one record per cone.
template <typename T>
class ConeSetT {
 public:
  using Vec = Vec3T<T>;
  using Mat = Mat3T<T>;

  /// An empty set whose sensor 0 is +x.
  ConeSetT() { sensors_.fill(Vec::UnitX()); }
  /// An empty set whose sensor 0 is boresight_B. Domain: boresight_B finite,
  /// non-zero (normalised here); an InvalidArgument Error outside it.
  static Result<ConeSetT> withBoresight(const Vec& boresight_B) {
    ConeSetT set;
    const Status s = set.setSensor(0, boresight_B);
    if (!s) return s.error();
    return set;
  }

  /// The set in scalar U, each cone and boresight rounded from this one and
  /// not normalised again (cast<double>() of a double set is the set, bit
  /// for bit).
  template <typename U>
  ConeSetT<U> cast() const {
    ConeSetT<U> out;
    out.n_sensors_ = n_sensors_;
    for (int k = 0; k < n_sensors_; ++k)
      out.sensors_[static_cast<std::size_t>(k)] = sensors_[static_cast<std::size_t>(k)].template cast<U>();
    for (int i = 0; i < n_; ++i) out.cones_[static_cast<std::size_t>(i)] = (*this)[i].template cast<U>();
    out.n_ = n_;
    out.moving_ = moving_;
    out.one_sensor_ = one_sensor_;
    return out;
  }

  /// Adds a sensor and returns its index. Domain: boresight_B finite and
  /// non-zero (normalised here), fewer than kMaxSensors sensors so far; an
  /// InvalidArgument or CapacityExceeded Error outside it, the set
  /// unchanged. (The set starts with sensor 0: the first call gives 1.)
  Result<int> addSensor(const Vec& boresight_B) {
    if (n_sensors_ >= kMaxSensors) return Error{ErrorCode::CapacityExceeded, "at most 8 sensors are supported"};
    const Result<Vec> g = unit(boresight_B);
    if (!g) return g.error();
    sensors_[static_cast<std::size_t>(n_sensors_)] = *g;
    return n_sensors_++;
  }
  /// Replaces sensor k's boresight, and the copy in every cone on it.
  /// Domain: 0 <= k < sensorCount(), boresight_B as addSensor's; an
  /// InvalidArgument Error outside it, the set unchanged.
  Status setSensor(int k, const Vec& boresight_B) {
    // k < kMaxSensors too (n_sensors_ never exceeds it): g++ cannot see that
    // invariant and warns of the array's bound for a constant k otherwise.
    if (k < 0 || k >= n_sensors_ || k >= kMaxSensors)
      return Error{ErrorCode::InvalidArgument, "a sensor index must be one of the set's"};
    const Result<Vec> g = unit(boresight_B);
    if (!g) return g.error();
    sensors_[static_cast<std::size_t>(k)] = *g;
    for (int i = 0; i < n_; ++i)
      if (cones_[static_cast<std::size_t>(i)].sensor == k) cones_[static_cast<std::size_t>(i)].g = *g;
    return Status::success();
  }

  /// Adds cone c on sensor k. Domain: fewer than kMaxCones cones so far,
  /// 0 <= k < sensorCount(); a CapacityExceeded or InvalidArgument Error
  /// outside it, the set unchanged.
  Status add(ConeT<T> c, int sensor = 0) {
    if (n_ >= kMaxCones) return Error{ErrorCode::CapacityExceeded, "at most 16 keep-out cones are supported"};
    if (sensor < 0 || sensor >= n_sensors_ || sensor >= kMaxSensors)  // the last: as in setSensor
      return Error{ErrorCode::InvalidArgument, "a cone's sensor must be one of the set's"};
    c.sensor = sensor;
    c.g = sensors_[static_cast<std::size_t>(sensor)];
    moving_ = moving_ || isMoving(c);
    one_sensor_ = one_sensor_ && sensor == 0;
    cones_[static_cast<std::size_t>(n_++)] = c;
    return Status::success();
  }

  /// Sets cone i where it is at one instant, its kind and sensor kept: the
  /// axis, half-angle and their rates of m (a keep-in zone's stored as its
  /// keep-out mirror: axis -y', half-angle pi - theta, the same w, the
  /// half-angle's rates negated). Domain: 0 <= i < size(), m.axis finite
  /// and non-zero (normalised here), m.half_angle in (0, pi), every rate
  /// finite; an InvalidArgument Error outside it, the set unchanged.
  /// Allocation-free: one cosine and one logarithm when the half-angle
  /// changes (an Earth cone's each step), none when it is the one the cone
  /// holds (a Sun or Moon cone's), whose cos_half and log_norm are then kept.
  Status setMotion(int i, const ConeMotionT<T>& m) {
    if (i < 0 || i >= n_ || i >= kMaxCones) return Error{ErrorCode::InvalidArgument, "a cone index must be one of the set's"};
    const T n = m.axis.norm();
    if (!std::isfinite(n) || n == T(0)) return Error{ErrorCode::InvalidArgument, "cone axis must be finite and non-zero"};
    if (!(m.half_angle > T(0) && m.half_angle < T(std::numbers::pi)))
      return Error{ErrorCode::InvalidArgument, "cone half-angle must be in (0, pi) rad"};
    if (!m.axis_rate.allFinite() || !m.axis_rate_dot.allFinite() || !std::isfinite(m.half_angle_rate) ||
        !std::isfinite(m.half_angle_accel))
      return Error{ErrorCode::InvalidArgument, "a cone's rates must be finite"};
    ConeT<T>& c = cones_[static_cast<std::size_t>(i)];
    const bool in = c.kind == ConstraintKind::KeepIn;
    const T sign = in ? T(-1) : T(1);
    c.axis = sign * m.axis / n;
    c.axis_rate = m.axis_rate;
    c.axis_rate_dot = m.axis_rate_dot;
    c.half_angle_rate = sign * m.half_angle_rate;
    c.half_angle_accel = sign * m.half_angle_accel;
    // The same half-angle, the same double: cos_half and log_norm are what
    // the cone was given with it (by fromAxisAngle, keepIn, setMotion, or
    // rounded by cast from a double cone), and are kept.
    if (m.half_angle != c.zone_half_angle) {
      c.zone_half_angle = m.half_angle;
      c.half_angle = in ? T(std::numbers::pi) - m.half_angle : m.half_angle;
      // As fromAxisAngle and keepIn form them: a narrow keep-in zone keeps its precision.
      c.cos_half = sign * std::cos(m.half_angle);
      if (in) {
        const T sh = std::sin(T(0.5) * m.half_angle);
        c.log_norm = std::log(T(2) * sh * sh);
      } else {
        c.log_norm = std::log1p(c.cos_half);
      }
    }
    // A moving cone makes the set moving; one that stopped asks the others.
    moving_ = isMoving(c);
    for (int j = 0; j < n_ && !moving_; ++j) moving_ = isMoving((*this)[j]);
    return Status::success();
  }

  /// Every cone's place and motion from `other`, a set of the same shape:
  /// the same count, sensors and boresights, each cone's kind and sensor
  /// (what sameConeShape checks). The set `*this = other` gives, without
  /// copying the unused capacity beyond size() (a law's setCones, each
  /// control period: the 3 cones of a sky scenario, not all 16 places).
  void setConesFrom(const ConeSetT& other) {
    for (int i = 0; i < n_ && i < kMaxCones; ++i)
      cones_[static_cast<std::size_t>(i)] = other.cones_[static_cast<std::size_t>(i)];
    moving_ = other.moving_;
  }

  int size() const { return n_; }
  bool empty() const { return n_ == 0; }
  const ConeT<T>& operator[](int i) const { return cones_[static_cast<std::size_t>(i)]; }
  int sensorCount() const { return n_sensors_; }
  /// Sensor k's boresight g, body frame, unit [-] (sensor 0 by default).
  const Vec& boresight(int k = 0) const { return sensors_[static_cast<std::size_t>(k)]; }
  /// Whether some cone moves: an axis turns (a non-zero ConeT::axis_rate
  /// or axis_rate_dot) or a half-angle changes (half_angle_rate or
  /// half_angle_accel non-zero).
  bool moving() const { return moving_; }
  /// Whether every cone is on sensor 0 (the potential then forms sum_i w_i g^T once).
  bool oneSensor() const { return one_sensor_; }
  /// The set at time t [s]: each turning axis at axisAt(t), with the same
  /// rate. Domain: t finite.
  ConeSetT atTime(T t) const {
    ConeSetT out = *this;
    for (int i = 0; i < n_; ++i) {
      ConeT<T>& c = out.cones_[static_cast<std::size_t>(i)];
      c.axis = (*this)[i].axisAt(t);
    }
    return out;
  }
  /// src.atTime(dt).inFrame(R_ND) written into this set, bit for bit, for a
  /// set of src's shape (as setConesFrom): each cone of src with its axis at
  /// dt, then the axis and its rates in frame D, without the two whole-set
  /// temporaries (a law's update on moving cones, each control step).
  /// Domain: dt finite, R_ND in SO(3).
  void setAtTimeInFrame(const ConeSetT& src, T dt, const Mat& R_ND) {
    for (int i = 0; i < n_ && i < kMaxCones; ++i) {
      const ConeT<T>& from = src.cones_[static_cast<std::size_t>(i)];
      ConeT<T>& c = cones_[static_cast<std::size_t>(i)];
      c = from;
      c.axis = R_ND.transpose() * from.axisAt(dt);
      if (from.axis_rate != Vec::Zero()) c.axis_rate = R_ND.transpose() * from.axis_rate;
      if (from.axis_rate_dot != Vec::Zero()) c.axis_rate_dot = R_ND.transpose() * from.axis_rate_dot;
    }
    moving_ = src.moving_;
  }
  /// The largest |axis_rate| [rad/s] (0 without turning axes).
  T maxAxisRate() const {
    T r = T(0);
    for (int i = 0; i < n_; ++i) r = std::max(r, (*this)[i].axis_rate.norm());
    return r;
  }

  /// The same cones with their axes, and the axes' rates, expressed in
  /// frame D: y_i = R_ND^T y'_i. Domain: R_ND in SO(3).
  ConeSetT inFrame(const Mat& R_ND) const {
    ConeSetT out = *this;
    for (int i = 0; i < n_; ++i) {
      const std::size_t ui = static_cast<std::size_t>(i);
      out.cones_[ui].axis = R_ND.transpose() * cones_[ui].axis;
      if (cones_[ui].axis_rate != Vec::Zero()) out.cones_[ui].axis_rate = R_ND.transpose() * cones_[ui].axis_rate;
      if (cones_[ui].axis_rate_dot != Vec::Zero())
        out.cones_[ui].axis_rate_dot = R_ND.transpose() * cones_[ui].axis_rate_dot;
    }
    return out;
  }

  /// Admissibility margin m_i = cos(theta_i) - y_i^T R g [-], > 0 outside
  /// cone i. R maps body to the frame the axes are in. Domain: R in SO(3).
  T margin(int i, const Mat& R) const {
    return (*this)[i].cos_half - (*this)[i].axis.dot(R * (*this)[i].g);
  }

  /// Angular margin: angle from the boresight to axis i minus theta_i [rad],
  /// > 0 outside cone i (for a keep-in zone: theta minus the angle to its
  /// axis, > 0 inside it). Computed with atan2, accurate at all angles.
  T angularMargin(int i, const Mat& R) const { return angularMarginOf(i, R * (*this)[i].g); }
  /// The same for cone i's boresight already in the axes' frame, b = R g_i [rad].
  T angularMarginOf(int i, const Vec& b) const {
    const Vec& y = (*this)[i].axis;
    return angleBetween(y, b) - (*this)[i].half_angle;
  }

  /// The smallest angular margin over all cones [rad]; +inf without cones.
  T minAngularMargin(const Mat& R, int* which = nullptr) const {
    T best = std::numeric_limits<T>::infinity();
    for (int i = 0; i < n_; ++i) {
      const T a = angularMargin(i, R);
      if (a < best) {
        best = a;
        if (which) *which = i;
      }
    }
    return best;
  }

  /// Pairs on one sensor whose closures intersect, in their keep-out forms:
  /// separation <= theta_i + theta_j. Writes up to out.size() pairs, returns
  /// how many pairs overlap. (Cones on different sensors constrain different
  /// directions; Assumption 3 does not speak of them.)
  template <std::size_t N>
  int overlaps(std::array<ConeOverlap, N>& out) const {
    int k = 0;
    for (int i = 0; i < n_; ++i)
      for (int j = i + 1; j < n_; ++j) {
        if ((*this)[i].sensor != (*this)[j].sensor) continue;
        const Vec& a = (*this)[i].axis;
        const Vec& b = (*this)[j].axis;
        const T sep = angleBetween(a, b);
        const T sum = (*this)[i].half_angle + (*this)[j].half_angle;
        if (sep <= sum) {
          if (static_cast<std::size_t>(k) < N) out[static_cast<std::size_t>(k)] = {i, j, sep, sum};
          ++k;
        }
      }
    return k;
  }

 private:
  template <typename>
  friend class ConeSetT;  // cast() sets another scalar's boresights as they are

  static bool isMoving(const ConeT<T>& c) {
    return c.axis_rate != Vec::Zero() || c.axis_rate_dot != Vec::Zero() || c.half_angle_rate != T(0) ||
           c.half_angle_accel != T(0);
  }

  static Result<Vec> unit(const Vec& v) {
    const T n = v.norm();
    if (!std::isfinite(n) || n == T(0)) return Error{ErrorCode::InvalidArgument, "boresight must be finite and non-zero"};
    return Vec(v / n);
  }

  std::array<ConeT<T>, kMaxCones> cones_{};
  int n_ = 0;
  std::array<Vec, kMaxSensors> sensors_;
  int n_sensors_ = 1;
  bool moving_ = false;     // some cone moves (isMoving)
  bool one_sensor_ = true;  // every cone is on sensor 0
};
using ConeSet = ConeSetT<double>;

}  // namespace keepout
