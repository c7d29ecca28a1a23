#pragma once
// The spacecraft's orbit about the Earth, in N = the GCRF (ICRS axes,
// geocentric), analytic in time (docs/sky.md, "Orbit"; docs/theory.md,
// SK3-SK4):
//   kepler  the two-body ellipse;
//   j2      the same ellipse with the secular first-order J2 rates of the
//           node, the argument of perigee and the mean anomaly (mean
//           elements, no short-period terms).
// r(t) = R_z(Omega_dot t) R_NP R_z(omega_dot t) p(M0 + M_dot t), with R_NP
// the perifocal frame at the epoch (columns: perigee P, Q, normal W) and
// p(M) the in-plane position of the ellipse. Velocity and acceleration are
// its exact time derivatives (the acceleration is the model's, -mu r/|r|^3
// under kepler; under j2 it is d^2r/dt^2 of the mean-element motion, not
// the force with its short-period terms).

#include "keepout/geometry/so3.hpp"
#include "keepout/result.hpp"

namespace keepout::sky {

/// The orbit's dynamics.
enum class OrbitModel { Kepler = 0, J2 = 1 };

/// Classical elements at the epoch (t = 0), in N. Angles in degrees, as a
/// scenario states them.
struct OrbitElements {
  double a_km = 0;      // semi-major axis [km]
  double e = 0;         // eccentricity [-], in [0, 1)
  double i_deg = 0;     // inclination [deg], in [0, 180]
  double raan_deg = 0;  // right ascension of the ascending node [deg]
  double argp_deg = 0;  // argument of perigee [deg]
  double nu_deg = 0;    // true anomaly at the epoch [deg]
};

/// Position, velocity and acceleration, in N.
struct OrbitState {
  Vec3 r_N_km = Vec3::Zero();       // [km]
  Vec3 v_N_km_s = Vec3::Zero();     // [km/s]
  Vec3 a_N_km_s2 = Vec3::Zero();    // [km/s^2]
};

/// The lowest perigee altitude, a(1 - e) - R_E, an orbit may have [km]: a
/// metre. The limb radius's rate grows as 1/sqrt(altitude) near the surface;
/// at 1 m its cosine is still 5.6e-4, far above the interpolation's error of
/// its sine (~1e-11, sky/sky_model.hpp).
inline constexpr double kMinPerigeeAltitude_km = 1e-3;

/// The largest apogee a(1 + e) an orbit may have [km]: the Earth's Hill
/// sphere, beyond which the Sun's pull exceeds the Earth's and no geocentric
/// ellipse describes the motion.
inline constexpr double kMaxApogee_km = 1.5e6;

class Orbit {
 public:
  /// From elements. Domain: every element finite; a_km > 0; e in [0, 1);
  /// i_deg in [0, 180]; the perigee a(1-e) above the Earth's surface
  /// (R_E = 6378.137 km) by kMinPerigeeAltitude_km; the apogee a(1+e) at
  /// most kMaxApogee_km. Refused
  /// with the rule it broke otherwise.
  static Result<Orbit> fromElements(OrbitModel model, const OrbitElements& el);

  /// A circular orbit altitude_km above R_E: a = R_E + altitude, e = 0; the
  /// argument of latitude at the epoch is argp_deg + nu_deg. Domain:
  /// altitude_km finite and >= kMinPerigeeAltitude_km; the rest as
  /// fromElements.
  static Result<Orbit> circular(OrbitModel model, double altitude_km, double i_deg, double raan_deg,
                                double arg_latitude_deg);

  /// From the state at the epoch, in N: at(0) returns it. Under j2 the
  /// ellipse is the one whose mean-element motion has this state at t = 0
  /// (no short-period terms: the state is taken as the mean one). Domain: finite; r and v not parallel; the orbit
  /// elliptic (v^2/2 - mu/|r| < 0); perigee and apogee as fromElements.
  static Result<Orbit> fromState(OrbitModel model, const Vec3& r_N_km, const Vec3& v_N_km_s);

  /// The state at t seconds from the epoch. Domain: t finite. Exact to the
  /// rounding of the ellipse's evaluation (no integration, no step size).
  OrbitState at(double t_s) const;

  /// The same motion with its epoch dt_s seconds later:
  /// shifted(dt).at(t) = at(t + dt), to rounding. The node and the perigee
  /// are turned by their secular rates over dt, the mean anomaly advanced
  /// (SK3-SK4). A campaign's dispersed epoch moves the orbit's phase with
  /// it (docs/montecarlo.md). Domain: dt_s finite.
  Orbit shifted(double dt_s) const;

  OrbitModel model() const { return model_; }
  double semiMajorAxis_km() const { return a_; }
  double eccentricity() const { return e_; }
  double inclination_rad() const;
  /// sqrt(mu / a^3), the two-body mean motion [rad/s].
  double keplerMeanMotion_rad_s() const { return n_; }
  /// The secular rates: node, argument of perigee, mean anomaly [rad/s]
  /// (0, 0, n under kepler).
  double raanRate_rad_s() const { return raan_rate_; }
  double argpRate_rad_s() const { return argp_rate_; }
  double meanAnomalyRate_rad_s() const { return M_rate_; }
  /// The anomalistic period 2 pi / M_dot [s] (perigee to perigee).
  double period_s() const;
  /// The perifocal frame at the epoch: columns P (to the perigee), Q, W
  /// (the orbit normal), in N.
  const Mat3& R_NP() const { return R_NP_; }

  /// The sun-synchronous inclination of a circular j2 orbit altitude_km above
  /// R_E: the i whose node drift matches the Sun's mean motion, 360 deg per
  /// tropical year (365.2421897 d), cos i = -Omega_dot_sun / (3/2 n J2 (R_E/a)^2)
  /// [rad]. Domain: altitude_km > 0 with |cos i| <= 1 (below about 5980 km).
  static Result<double> sunSynchronousInclination_rad(double altitude_km);

 private:
  Orbit() = default;  // through the factories only

  // The ellipse through (r, v) with the model's rates.
  static Result<Orbit> osculating(OrbitModel model, const Vec3& r_N_km, const Vec3& v_N_km_s);
  static Result<Orbit> build(OrbitModel model, const Mat3& R_NP, double a, double e, double M0);

  OrbitModel model_ = OrbitModel::Kepler;
  Mat3 R_NP_ = Mat3::Identity();  // perifocal frame at the epoch, in N
  double a_ = 0;          // semi-major axis [km]
  double e_ = 0;          // eccentricity [-]
  double b_over_a_ = 1;   // sqrt(1 - e^2) [-]
  double n_ = 0;          // two-body mean motion [rad/s]
  double M0_ = 0;         // mean anomaly at the epoch [rad]
  double M_rate_ = 0;     // [rad/s]
  double raan_rate_ = 0;  // [rad/s]
  double argp_rate_ = 0;  // [rad/s]
};

}  // namespace keepout::sky
