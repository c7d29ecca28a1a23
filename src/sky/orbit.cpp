// The analytic orbit (include/keepout/sky/orbit.hpp; docs/theory.md, SK3-SK4).

#include "keepout/sky/orbit.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "keepout/sky/constants.hpp"
#include "keepout/sky/kepler.hpp"
#include "keepout/tolerances.hpp"

namespace keepout::sky {
namespace {

constexpr Error kNotFinite{ErrorCode::InvalidArgument, "every element must be finite"};
constexpr Error kBadA{ErrorCode::InvalidArgument, "a_km must be positive"};
constexpr Error kBadE{ErrorCode::InvalidArgument,
                      "e must be in [0, 1): keepout models closed (elliptic) orbits"};
constexpr Error kBadI{ErrorCode::InvalidArgument, "i_deg must be in [0, 180]"};
constexpr Error kLowPerigee{ErrorCode::InvalidArgument,
                            "the perigee a(1 - e) must be above the Earth's surface, R_E = 6378.137 km "
                            "(by 1 m at least)"};
constexpr Error kHighApogee{ErrorCode::InvalidArgument,
                            "the apogee a(1 + e) must be at most 1.5e6 km, the Earth's Hill sphere "
                            "(beyond it the Sun's pull dominates)"};
constexpr Error kBadAltitude{ErrorCode::InvalidArgument,
                             "altitude_km must be finite and at least 0.001 (a circular orbit above "
                             "R_E = 6378.137 km)"};
constexpr Error kStateNotFinite{ErrorCode::InvalidArgument, "r_km and v_km_s must be finite"};
constexpr Error kNoMomentum{ErrorCode::InvalidArgument,
                            "r_km must be non-zero and v_km_s not parallel to it (the orbit needs a plane)"};
constexpr Error kNotElliptic{ErrorCode::InvalidArgument,
                             "the state is not on a closed orbit: |v|^2/2 - mu/|r| >= 0, so e >= 1"};
constexpr Error kNoSso{ErrorCode::InvalidArgument,
                       "no sun-synchronous inclination at this altitude (J2's node drift is too slow)"};

constexpr double kDeg = std::numbers::pi / 180.0;

// The mean motion of the Sun, 2 pi per tropical year of 365.2421897 days
// (Astronomical Almanac, the mean tropical year at J2000) [rad/s].
constexpr double kSunMeanMotion = 2.0 * std::numbers::pi / (365.2421897 * kSecondsPerDay);

// R_z(angle), the rotation about N's z axis (the pole).
Mat3 rotZ(double angle) {
  const double c = std::cos(angle), s = std::sin(angle);
  Mat3 R;
  R << c, -s, 0, s, c, 0, 0, 0, 1;
  return R;
}

Mat3 rotX(double angle) {
  const double c = std::cos(angle), s = std::sin(angle);
  Mat3 R;
  R << 1, 0, 0, 0, c, -s, 0, s, c;
  return R;
}

// z^ x: the generator of rotations about z.
Vec3 zCross(const Vec3& x) { return Vec3(-x.y(), x.x(), 0.0); }

// The mean anomaly of true anomaly nu on an ellipse of eccentricity e.
double meanFromTrue(double nu, double e) {
  const double E = std::atan2(std::sqrt(1.0 - e * e) * std::sin(nu), e + std::cos(nu));
  return E - e * std::sin(E);
}

}  // namespace

Result<Orbit> Orbit::build(OrbitModel model, const Mat3& R_NP, double a, double e, double M0) {
  if (!(a > 0.0)) return kBadA;
  if (!(e >= 0.0 && e < 1.0)) return kBadE;
  if (!(a * (1.0 - e) >= kEarthRadius + kMinPerigeeAltitude_km)) return kLowPerigee;
  if (!(a * (1.0 + e) <= kMaxApogee_km)) return kHighApogee;
  Orbit o;
  o.model_ = model;
  o.R_NP_ = R_NP;
  o.a_ = a;
  o.e_ = e;
  o.b_over_a_ = std::sqrt((1.0 - e) * (1.0 + e));
  o.n_ = std::sqrt(kMuEarth / (a * a * a));
  o.M0_ = M0;
  o.M_rate_ = o.n_;
  if (model == OrbitModel::J2) {
    // SK4: the first-order secular rates of the mean elements (Vallado,
    // Fundamentals of Astrodynamics and Applications, 4th ed., ch. 9), p = a (1 - e^2).
    const double cos_i = R_NP(2, 2);  // W . z
    const double p = a * o.b_over_a_ * o.b_over_a_;
    const double k = 0.75 * o.n_ * kJ2 * (kEarthRadius / p) * (kEarthRadius / p);
    o.raan_rate_ = -2.0 * k * cos_i;
    o.argp_rate_ = k * (5.0 * cos_i * cos_i - 1.0);
    o.M_rate_ = o.n_ + k * o.b_over_a_ * (3.0 * cos_i * cos_i - 1.0);
  }
  return o;
}

Result<Orbit> Orbit::fromElements(OrbitModel model, const OrbitElements& el) {
  for (double x : {el.a_km, el.e, el.i_deg, el.raan_deg, el.argp_deg, el.nu_deg})
    if (!std::isfinite(x)) return kNotFinite;
  if (!(el.i_deg >= 0.0 && el.i_deg <= 180.0)) return kBadI;
  if (!(el.e >= 0.0 && el.e < 1.0)) return kBadE;
  const Mat3 R_NP_el = rotZ(el.raan_deg * kDeg) * rotX(el.i_deg * kDeg) * rotZ(el.argp_deg * kDeg);
  return build(model, R_NP_el, el.a_km, el.e, meanFromTrue(el.nu_deg * kDeg, el.e));
}

Result<Orbit> Orbit::circular(OrbitModel model, double altitude_km, double i_deg, double raan_deg,
                              double arg_latitude_deg) {
  if (!std::isfinite(altitude_km) || !(altitude_km >= kMinPerigeeAltitude_km)) return kBadAltitude;
  return fromElements(model, OrbitElements{kEarthRadius + altitude_km, 0.0, i_deg, raan_deg, 0.0, arg_latitude_deg});
}

Result<Orbit> Orbit::fromState(OrbitModel model, const Vec3& r, const Vec3& v) {
  if (!r.allFinite() || !v.allFinite()) return kStateNotFinite;
  Result<Orbit> o = osculating(model, r, v);
  if (!o || model == OrbitModel::Kepler) return o;
  // Under j2 the model's velocity adds the secular rates' terms to the
  // ellipse's own (the node's Omega_dot z x r among them, ~1e-4 of |v|), so
  // the ellipse is refitted until the model's state at t = 0 is the one
  // given. Each pass shrinks the mismatch by ~|M_dot/n - 1| ~ 1e-3.
  Vec3 v_ellipse = v;
  for (int i = 0; i < tol::kOrbitStatePasses; ++i) {
    const Vec3 dv = v - o->at(0.0).v_N_km_s;
    if (dv.norm() <= tol::kOrbitStateMatch * v.norm()) break;
    v_ellipse += dv;
    o = osculating(model, r, v_ellipse);
    if (!o) return o;
  }
  return o;
}

Result<Orbit> Orbit::osculating(OrbitModel model, const Vec3& r, const Vec3& v) {
  const Vec3 h = r.cross(v);
  const double r_norm = r.norm();
  if (!(r_norm > 0.0) || !(h.norm() > 0.0)) return kNoMomentum;
  const double energy = 0.5 * v.squaredNorm() - kMuEarth / r_norm;
  if (!(energy < 0.0)) return kNotElliptic;
  const double a = -kMuEarth / (2.0 * energy);
  // The eccentricity vector points to the perigee; on a circular orbit
  // (e = 0 exactly) any in-plane axis will do, and r's is taken.
  const Vec3 e_vec = ((v.squaredNorm() - kMuEarth / r_norm) * r - r.dot(v) * v) / kMuEarth;
  const double e = e_vec.norm();
  if (!(e < 1.0)) return kNotElliptic;
  const Vec3 W = h.normalized();
  const Vec3 P = e > 0.0 ? Vec3(e_vec / e) : Vec3(r / r_norm);
  const Vec3 Q = W.cross(P);
  Mat3 R_NP_rv;  // the perifocal axes from the state
  R_NP_rv << P, Q, W;
  const double nu = std::atan2(Q.dot(r), P.dot(r));
  return build(model, R_NP_rv, a, e, meanFromTrue(nu, e));
}

OrbitState Orbit::at(double t_s) const {
  const KeplerSolution k = solveKepler(M0_ + M_rate_ * t_s, e_);
  // SK3: the ellipse in the perifocal plane, p(M), and its derivatives in M:
  // dp/dM = dp/dE / (1 - e cos E), d^2p/dM^2 = -p / (1 - e cos E)^3 (so that
  // n^2 d^2p/dM^2 = -mu p/|p|^3). 1 - e cos E = (1-e) + 2 e sin^2(E/2)
  // keeps its precision near perigee of an eccentric orbit.
  const double s_half = std::sin(0.5 * k.E);
  const double denom = (1.0 - e_) + 2.0 * e_ * s_half * s_half;
  const Vec3 p(a_ * (k.cos_E - e_), a_ * b_over_a_ * k.sin_E, 0.0);
  const Vec3 dp = Vec3(-a_ * k.sin_E, a_ * b_over_a_ * k.cos_E, 0.0) / denom;
  const Vec3 ddp = -p / (denom * denom * denom);
  // The argument of perigee turns the ellipse in its plane (C = R_z(omega_dot t)),
  // the node turns the plane about N's pole (A = R_z(Omega_dot t)).
  const double wd = argp_rate_, Md = M_rate_, Od = raan_rate_;
  const Vec3 q = wd * zCross(p) + Md * dp;
  const Vec3 dq = wd * zCross(q) + wd * Md * zCross(dp) + Md * Md * ddp;
  const Mat3 R = R_NP_ * rotZ(wd * t_s);
  const Vec3 x = R * p, dx = R * q, ddx = R * dq;
  const Mat3 A = rotZ(Od * t_s);
  OrbitState s;
  s.r_N_km = A * x;
  s.v_N_km_s = A * (dx + Od * zCross(x));
  s.a_N_km_s2 = A * (ddx + 2.0 * Od * zCross(dx) + Od * Od * zCross(zCross(x)));
  return s;
}

Orbit Orbit::shifted(double dt_s) const {
  // r(t + dt) = R_z(Od (t + dt)) R_NP R_z(wd (t + dt)) p(M0 + Md (t + dt)):
  // the rotations by dt join R_NP on either side, and the rates, which
  // depend on a, e and W . z alone, are unchanged.
  Orbit o = *this;
  o.R_NP_ = rotZ(raan_rate_ * dt_s) * R_NP_ * rotZ(argp_rate_ * dt_s);
  o.M0_ = std::remainder(M0_ + M_rate_ * dt_s, 2.0 * std::numbers::pi);
  return o;
}

double Orbit::inclination_rad() const { return std::acos(std::clamp(R_NP_(2, 2), -1.0, 1.0)); }

double Orbit::period_s() const { return 2.0 * std::numbers::pi / M_rate_; }

Result<double> Orbit::sunSynchronousInclination_rad(double altitude_km) {
  if (!std::isfinite(altitude_km) || !(altitude_km > 0.0)) return kBadAltitude;
  const double a = kEarthRadius + altitude_km;
  const double n = std::sqrt(kMuEarth / (a * a * a));
  const double cos_i = -kSunMeanMotion / (1.5 * n * kJ2 * (kEarthRadius / a) * (kEarthRadius / a));
  if (!(cos_i >= -1.0)) return kNoSso;
  return std::acos(cos_i);
}

}  // namespace keepout::sky
