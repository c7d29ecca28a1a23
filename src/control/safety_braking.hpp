#pragma once
// S7's braking torque (docs/safety.md): when no torque keeps the rows, the
// filter applies the torque in the box that maximises the critical cone's
// barrier at the end of the period, predicted to second order in T. That is
//   argmin u^T H u / 2 + c^T u  over the box |u_k| <= U_k,
// H symmetric positive-definite, solved exactly here. Private to src/control.

#include <Eigen/Dense>
#include <cmath>

#include "keepout/geometry/so3.hpp"
#include "keepout/limits.hpp"
#include "keepout/platform.hpp"
#include "keepout/tolerances.hpp"

namespace keepout::detail {
// Internal linkage, as for the file-local helpers they are: each source
// that includes this header inlines them as its own.
namespace {

// One of the box's patterns: each component free (0), at -U_k (1) or at
// +U_k (2), coded in base 3.
struct BoxPattern {
  int state[3]{};
  int free_idx[3]{};
  int n_free = 0;
  explicit BoxPattern(int code) {
    for (int a = 0, r = code; a < 3; ++a, r /= 3) state[a] = r % 3;
    for (int a = 0; a < 3; ++a)
      if (state[a] == 0) free_idx[n_free++] = a;
  }
};

// The KKT conditions at u: the gradient H u + c points out of the box at
// every bound, and is zero (to tol::kBoxStationarity) at every free component.
template <typename T>
KEEPOUT_ALWAYS_INLINE bool kktHolds(const Mat3T<T>& H, const Vec3T<T>& c, const Vec3T<T>& U, const Vec3T<T>& u) {
  const Vec3T<T> Hu = H * u;
  const Vec3T<T> grad = Hu + c;
  for (int a = 0; a < 3; ++a) {
    const bool lower = u[a] == -U[a], upper = u[a] == U[a];
    if ((lower && grad[a] < T(0)) || (upper && grad[a] > T(0))) return false;
    if (!lower && !upper &&
        std::abs(grad[a]) > tol::Precision<T>::kBoxStationarity * (std::abs(c[a]) + std::abs(Hu[a])))
      return false;
  }
  return true;
}

// The pattern's point: its bounds set, its free part solving H u = -c.
// False when the free part leaves the box.
template <typename T>
KEEPOUT_ALWAYS_INLINE bool patternPoint(const Mat3T<T>& H, const Vec3T<T>& c, const Vec3T<T>& U, const BoxPattern& p,
                                        Vec3T<T>& u) {
  u = Vec3T<T>::Zero();
  for (int a = 0; a < 3; ++a)
    if (p.state[a] != 0) u[a] = p.state[a] == 1 ? -U[a] : U[a];
  if (p.n_free == 0) return true;
  const int n_free = p.n_free;
  Eigen::Matrix<T, Eigen::Dynamic, Eigen::Dynamic, 0, 3, 3> Hff(n_free, n_free);
  Eigen::Matrix<T, Eigen::Dynamic, 1, 0, 3, 1> rhs(n_free);
  for (int i = 0; i < n_free; ++i) {
    rhs[i] = -c[p.free_idx[i]];
    for (int a = 0; a < 3; ++a)
      if (p.state[a] != 0) rhs[i] -= H(p.free_idx[i], a) * u[a];
    for (int j = 0; j < n_free; ++j) Hff(i, j) = H(p.free_idx[i], p.free_idx[j]);
  }
  const Eigen::Matrix<T, Eigen::Dynamic, 1, 0, 3, 1> uf = Hff.ldlt().solve(rhs);
  bool inside = true;
  for (int i = 0; i < n_free; ++i) {
    inside = inside && uf[i] >= -U[p.free_idx[i]] && uf[i] <= U[p.free_idx[i]];
    u[p.free_idx[i]] = uf[i];
  }
  return inside;
}

// argmin u^T H u / 2 + c^T u over the box (S7), H symmetric positive-
// definite, H_inv its inverse. Exact: each component is free, at -U_k or at
// +U_k; the one pattern whose free part solves H u = -c inside the box, with
// the gradient pointing out of the box at every bound, is the minimiser.
// The patterns are tried in a fixed order, so ties resolve deterministically;
// patterns gets how many were tried (<= limits::kBoxPatterns).
template <typename T>
KEEPOUT_ALWAYS_INLINE Vec3T<T> minimiseOverBox(const Mat3T<T>& H, const Mat3T<T>& H_inv, const Vec3T<T>& c,
                                               const Vec3T<T>& U, int& patterns) {
  using Vec = Vec3T<T>;
  patterns = 0;
  // The clipped unconstrained minimiser is exact when H is diagonal (the
  // usual principal-axes inertia): try it before the patterns.
  Vec clipped = (-(H_inv * c)).cwiseMax(-U).cwiseMin(U);
  if (kktHolds<T>(H, c, U, clipped)) return clipped;
  for (int code = 0; code < limits::kBoxPatterns; ++code) {
    ++patterns;
    const BoxPattern p(code);
    Vec u;
    if (!patternPoint<T>(H, c, U, p, u)) continue;
    const Vec grad = H * u + c;
    bool optimal = true;
    for (int a = 0; a < 3; ++a)
      optimal = optimal && (p.state[a] != 1 || grad[a] >= T(0)) && (p.state[a] != 2 || grad[a] <= T(0));
    if (optimal) return u;
  }
  return clipped;  // rounding left no pattern exactly optimal: the clipped unconstrained minimiser
}

}  // namespace
}  // namespace keepout::detail
