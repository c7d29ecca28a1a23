// The wheel allocation (dynamics/reaction_wheels.hpp, allocateWheels;
// docs/actuators.md "Allocation").
//
// The motor torques are u = s c + g + z n: c = -P tau_c carries the law's
// torque, g = -P (omega x G h) the gyroscopic compensation, n the null
// vector of the working axes (G n = 0, so z moves no body torque). The body
// then receives s tau_c at the control instant. Each wheel's limits are an
// interval lo_i <= u_i <= hi_i containing 0, so the feasible (s, z) form a
// convex polygon; the largest s in it is found exactly by intersecting the
// half-lines that each pair of (lower, upper) bounds on z gives for s.

#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <limits>

#include "keepout/dynamics/reaction_wheels.hpp"

namespace keepout {

namespace {

/// s in [lo, hi], narrowed by a s <= b.
struct Interval {
  double lo = 0.0, hi = 1.0;
  void add(double a, double b) {
    if (a > 0.0) hi = std::min(hi, b / a);
    else if (a < 0.0) lo = std::max(lo, b / a);
    else if (b < 0.0) hi = -std::numeric_limits<double>::infinity();  // 0 <= b fails for every s
  }
  bool empty() const { return !(lo <= hi); }
};

/// z >= base + slope s (lower) or z <= base + slope s (upper).
struct Line {
  double base, slope;
  double at(double s) const { return base + slope * s; }
};

/// The largest s in [0, 1] with lo <= s c + g + z n <= hi for some z (the
/// null coordinate, with one redundant working wheel), and the z nearest 0
/// there. False when no s in [0, 1] fits.
bool largestScale(const WheelArray& w, const WheelVec& c, const WheelVec& g, const WheelVec& lo, const WheelVec& hi,
                  double& s_out, double& z_out) {
  const WheelVec& nv = w.nullVector();
  const bool redundant = w.workingCount() == 4;
  Interval s;
  Line lower[kMaxWheels], upper[kMaxWheels];
  int m = 0;
  for (int i = 0; i < w.size(); ++i) {
    if (w.wheel(i).failed) continue;
    // lo_i - g_i <= s c_i + z n_i <= hi_i - g_i
    const double a = lo[i] - g[i], b = hi[i] - g[i];
    if (!redundant || std::abs(nv[i]) <= tol::kWheelNullComponent) {
      s.add(c[i], b);    // s c_i <= b
      s.add(-c[i], -a);  // s c_i >= a
      continue;
    }
    const double k = 1.0 / nv[i];
    const Line from_a{a * k, -c[i] * k}, from_b{b * k, -c[i] * k};
    lower[m] = nv[i] > 0.0 ? from_a : from_b;
    upper[m] = nv[i] > 0.0 ? from_b : from_a;
    ++m;
  }
  // Every lower bound on z below every upper one: (L.slope - U.slope) s <= U.base - L.base.
  for (int i = 0; i < m; ++i)
    for (int j = 0; j < m; ++j)
      if (i != j) s.add(lower[i].slope - upper[j].slope, upper[j].base - lower[i].base);
  if (s.empty()) return false;
  s_out = s.hi;
  z_out = 0.0;
  if (m > 0) {
    double zl = -std::numeric_limits<double>::infinity(), zu = std::numeric_limits<double>::infinity();
    for (int i = 0; i < m; ++i) {
      zl = std::max(zl, lower[i].at(s.hi));
      zu = std::min(zu, upper[i].at(s.hi));
    }
    z_out = zl <= zu ? std::clamp(0.0, zl, zu) : 0.5 * (zl + zu);
  }
  return true;
}

}  // namespace

WheelCommand allocateWheels(const WheelArray& w, const Vec3& tau_c_B, const Vec3& omega_B, const WheelVec& h,
                            const WheelVec& Omega, const WheelVec& f, double T) {
  const int n = w.size();
  const WheelPinv& P = w.pinv();
  const WheelVec c = -(P * tau_c_B);
  const WheelVec g = -(P * omega_B.cross(w.storedMomentumB(h)));
  WheelVec lo(n), hi(n);
  WheelCommand out;
  out.u = c + g;
  bool inside = true;
  for (int i = 0; i < n; ++i) {
    w.motorInterval(i, Omega[i], f[i], T, lo[i], hi[i]);
    if (out.u[i] < lo[i] || out.u[i] > hi[i]) {
      inside = false;
      // A bound below the torque/power limit is the speed cut's.
      const double m = w.torqueBound(i, Omega[i]);
      if (std::abs(out.u[i]) > m) out.flags.torque = true;
      if ((out.u[i] > hi[i] && hi[i] < m) || (out.u[i] < lo[i] && lo[i] > -m)) out.flags.speed = true;
    }
  }
  if (inside) return out;  // the minimum-norm solution, bit for bit

  double z = 0.0;
  if (!largestScale(w, c, g, lo, hi, out.scale, z)) {
    // Not even the gyroscopic term fits the limits: clip the minimum-norm torques.
    out.compensated = false;
    out.scale = 0.0;
    for (int i = 0; i < n; ++i) out.u[i] = std::clamp(out.u[i], lo[i], hi[i]);
    return out;
  }
  const WheelVec& nv = w.nullVector();
  for (int i = 0; i < n; ++i)
    out.u[i] = w.wheel(i).failed ? 0.0 : std::clamp(out.scale * c[i] + g[i] + z * nv[i], lo[i], hi[i]);
  return out;
}

double capacityAlong(const WheelArray& w, const WheelVec& bound, const Vec3& e_B) {
  // s e = G x, x = s P e + z n: the scale search of the allocation, with
  // e stretched past every reachable length so that s < 1.
  const double K = 2.0 * bound.cwiseAbs().sum() + 1.0;
  const WheelVec c = w.pinv() * (K * e_B.normalized());
  WheelVec lo = -bound, hi = bound;
  for (int i = 0; i < w.size(); ++i)
    if (w.wheel(i).failed) lo[i] = hi[i] = 0.0;
  double s = 0.0, z = 0.0;
  return largestScale(w, c, WheelVec::Zero(w.size()), lo, hi, s, z) ? s * K : 0.0;
}

double wheelTorqueCube(const WheelArray& w) {
  WheelVec u(w.size());
  for (int i = 0; i < w.size(); ++i) u[i] = w.torqueBound(i, w.wheel(i).max_speed);  // the worst speed
  // The zonotope is symmetric: four of the eight vertices suffice.
  double c = std::numeric_limits<double>::infinity();
  for (const Vec3& v : {Vec3(1, 1, 1), Vec3(1, 1, -1), Vec3(1, -1, 1), Vec3(-1, 1, 1)})
    c = std::min(c, capacityAlong(w, u, v) / std::sqrt(3.0));
  return c;
}

double wheelFrictionBound(const WheelArray& w) {
  double f2 = 0.0;
  for (int i = 0; i < w.size(); ++i) {
    const WheelSpec& s = w.wheel(i);
    const double f = s.viscous * s.max_speed + s.coulomb + s.stribeck;
    f2 += f * f;
  }
  const double G2 = Eigen::JacobiSVD<WheelAxes>(w.axes()).singularValues()(0);
  return G2 * std::sqrt(f2);
}

}  // namespace keepout
