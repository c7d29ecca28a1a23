#pragma once
// A body seen from the spacecraft: its unit direction in N with the first
// two time derivatives, and the Earth's limb radius with its two
// derivatives (docs/sky.md, "Bodies"; docs/theory.md, SK7-SK8). These are
// what a moving, resizing cone needs: the tracking law takes d/dt of each
// axis and half-angle, its kappa_dot term the second derivatives.
//   Sun, Moon:  s = r_body - r_sc (the spacecraft's own offset; for the
//               Moon the parallax, up to ~1 deg in LEO);
//   Earth:      s = -r_sc, and the limb's apparent radius asin(R_E / |r_sc|).
// Inline: the per-step model evaluates them at its knots (sky/sky_model.hpp).

#include <cmath>

#include "keepout/geometry/so3.hpp"
#include "keepout/sky/constants.hpp"

namespace keepout::sky {

/// The bodies the sky knows.
enum class Body { Sun = 0, Moon = 1, Earth = 2 };
inline constexpr int kBodyCount = 3;

inline const char* toString(Body b) {
  switch (b) {
    case Body::Sun: return "sun";
    case Body::Moon: return "moon";
    case Body::Earth: return "earth";
  }
  return "?";
}

/// A unit direction and its time derivatives, in N.
struct Direction {
  Vec3 u_N = Vec3::Zero();     // unit direction [-]
  Vec3 du_N = Vec3::Zero();    // du/dt [1/s]
  Vec3 ddu_N = Vec3::Zero();   // d^2u/dt^2 [1/s^2]
};

/// The Earth's limb radius seen from the spacecraft and its time derivatives.
struct LimbRadius {
  double rho_rad = 0;       // asin(R_E / |r|) [rad]
  double drho_rad_s = 0;    // [rad/s]
  double ddrho_rad_s2 = 0;  // [rad/s^2]
};

/// The range rho = |s| of a relative position and its scaled rates: with
/// w = 1/rho^2, alpha = rho_dot/rho = (s.s_dot) w and
/// beta = rho_ddot/rho = (s_dot.s_dot + s.s_ddot) w - alpha^2: dot products
/// of s and its derivatives, one division and one square root.
struct Range {
  double q = 0;        // rho^2 [km^2]
  double w = 0;        // 1/rho^2 [1/km^2]
  double inv_rho = 0;  // 1/rho [1/km]
  double alpha = 0;    // rho_dot/rho [1/s]
  double beta = 0;     // rho_ddot/rho [1/s^2]
};

/// Domain: s non-zero and finite.
inline Range rangeOf(const Vec3& s, const Vec3& ds, const Vec3& dds) {
  Range r;
  r.q = s.squaredNorm();
  r.w = 1.0 / r.q;
  r.inv_rho = std::sqrt(r.w);
  r.alpha = s.dot(ds) * r.w;
  r.beta = (ds.squaredNorm() + s.dot(dds)) * r.w - r.alpha * r.alpha;
  return r;
}

/// SK8: u = s/rho, u_dot = (s_dot - rho_dot u)/rho and
/// u_ddot = (s_ddot - rho_ddot u - 2 rho_dot u_dot)/rho, written with
/// rangeOf's alpha and beta as u_dot = (s_dot - alpha s)/rho and
/// u_ddot = (s_ddot - 2 alpha s_dot + (2 alpha^2 - beta) s)/rho. Domain: s
/// non-zero and finite (every body is far from the spacecraft: the Sun and
/// the Moon by ~1e5 km or more, the Earth's centre by more than R_E).
inline Direction directionOf(const Vec3& s, const Vec3& ds, const Vec3& dds, const Range& r) {
  Direction d;
  d.u_N = s * r.inv_rho;
  d.du_N = (ds - r.alpha * s) * r.inv_rho;
  d.ddu_N = (dds - (2.0 * r.alpha) * ds + (2.0 * r.alpha * r.alpha - r.beta) * s) * r.inv_rho;
  return d;
}

inline Direction directionOf(const Vec3& s, const Vec3& ds, const Vec3& dds) {
  return directionOf(s, ds, dds, rangeOf(s, ds, dds));
}

/// SK7: rho_L = asin(x), x = R_E/|r|, from the range of r: x_dot = -alpha x,
/// x_ddot = (2 alpha^2 - beta) x, cos rho_L = sqrt((|r|^2 - R_E^2)/|r|^2),
/// rho_L_dot = x_dot / cos rho_L, rho_L_ddot = x_ddot / cos rho_L +
/// x x_dot^2 / cos^3 rho_L. Domain: |r| > R_E (every orbit's perigee is
/// above the surface).
inline LimbRadius limbFromSine(double x, double x_dot, double x_ddot, double inv_cos) {
  LimbRadius L;
  L.rho_rad = std::asin(x);
  L.drho_rad_s = x_dot * inv_cos;
  L.ddrho_rad_s2 = (x_ddot + x * x_dot * x_dot * inv_cos * inv_cos) * inv_cos;
  return L;
}

/// The limb from its sine x = R_E/|r| and the sine's rates: cos rho_L =
/// sqrt((1 - x)(1 + x)). Domain: x in (0, 1).
inline LimbRadius limbFromSine(double x, double x_dot, double x_ddot) {
  return limbFromSine(x, x_dot, x_ddot, 1.0 / std::sqrt((1.0 - x) * (1.0 + x)));
}

inline LimbRadius earthLimb(const Range& r) {
  const double x = kEarthRadius * r.inv_rho;
  const double inv_cos = 1.0 / std::sqrt((r.q - kEarthRadius * kEarthRadius) * r.w);
  return limbFromSine(x, -r.alpha * x, (2.0 * r.alpha * r.alpha - r.beta) * x, inv_cos);
}

/// The limb from the spacecraft's r, v, a in N. Domain: |r| > R_E.
inline LimbRadius earthLimb(const Vec3& r, const Vec3& v, const Vec3& a) { return earthLimb(rangeOf(r, v, a)); }

}  // namespace keepout::sky
