#pragma once
// The projection of a torque onto a box and a few half-spaces (docs/safety.md,
// S9: the filter's problem when every cone has its own row):
//   minimise |u - u0|^2  subject to  |u_k| <= U_k (k < 3),  a_j . u <= b_j (j < m).
// Goldfarb and Idnani's dual active-set method with the identity Hessian:
// it starts at the unconstrained minimiser u0 and adds the most violated
// constraint, dropping an active one when its multiplier would turn
// negative. Every iterate is optimal for the constraints added so far, so
// the method ends in finitely many steps at the exact minimiser or with a
// constraint that no point of the others can meet (the problem is
// infeasible). Three unknowns: at most three constraints are active.
// Deterministic (ties go to the lower index), and it never allocates.

#include <array>
#include <cmath>
#include <limits>

#include <Eigen/Cholesky>

#include "keepout/geometry/so3.hpp"

namespace keepout {

template <typename T>
struct BoxRowsQpResult {
  Vec3T<T> u = Vec3T<T>::Zero();  // the minimiser; when infeasible, the last iterate
  bool feasible = false;          // false: no point meets every constraint (to tol)
  int iterations = 0;             // constraints added or dropped
};

/// Domain: U_k > 0 finite, m <= MaxRows, finite a_j and b_j, tol > 0 (the
/// violation a constraint may keep, in its own units, scaled by |a_j|).
template <typename T, int MaxRows>
BoxRowsQpResult<T> solveBoxRowsQp(const Vec3T<T>& u0, const Vec3T<T>& U, const std::array<Vec3T<T>, MaxRows>& a,
                                  const std::array<T, MaxRows>& b, int m, T tol) {
  using Vec = Vec3T<T>;
  constexpr int kMaxConstraints = 6 + MaxRows;
  // Constraint c: 0..5 the box (+e_k . u <= U_k, then -e_k . u <= U_k), 6.. the rows.
  const auto normal = [&](int c) -> Vec {
    if (c < 6) return (c < 3 ? T(1) : T(-1)) * Vec::Unit(c % 3);
    return a[static_cast<std::size_t>(c - 6)];
  };
  const auto bound = [&](int c) -> T { return c < 6 ? U[c % 3] : b[static_cast<std::size_t>(c - 6)]; };
  const int n_c = 6 + m;

  BoxRowsQpResult<T> out;
  Vec u = u0;
  std::array<int, 3> act{};         // active constraint indices
  std::array<T, 3> lam{};           // their multipliers (>= 0)
  int q = 0;
  // The active normals' Gram matrix inverse, (N^T N)^-1, rebuilt on change.
  const auto solveGram = [&](const Vec& v, std::array<T, 3>& r) {
    // r = (N^T N)^-1 N^T v, for q <= 3 linearly independent normals.
    Eigen::Matrix<T, 3, 3> G = Eigen::Matrix<T, 3, 3>::Identity();
    Vec rhs = Vec::Zero();
    for (int i = 0; i < q; ++i) {
      rhs[i] = normal(act[static_cast<std::size_t>(i)]).dot(v);
      for (int j = 0; j < q; ++j)
        G(i, j) = normal(act[static_cast<std::size_t>(i)]).dot(normal(act[static_cast<std::size_t>(j)]));
    }
    const Vec sol = G.ldlt().solve(rhs);
    for (int i = 0; i < 3; ++i) r[static_cast<std::size_t>(i)] = i < q ? sol[i] : T(0);
  };
  for (int guard = 0; guard < 4 * kMaxConstraints; ++guard) {
    // The most violated constraint, relative to its normal's size.
    int p = -1;
    T worst = T(0);
    for (int c = 0; c < n_c; ++c) {
      bool is_active = false;
      for (int i = 0; i < q; ++i) is_active = is_active || act[static_cast<std::size_t>(i)] == c;
      if (is_active) continue;
      const Vec nc = normal(c);
      const T scale = nc.norm();
      if (!(scale > T(0))) {
        if (bound(c) < -tol) return out;  // 0 <= b_j fails for every u
        continue;
      }
      const T viol = (nc.dot(u) - bound(c)) / scale;
      if (viol > tol && viol > worst) {
        worst = viol;
        p = c;
      }
    }
    if (p < 0) {
      out.u = u;
      out.feasible = true;
      return out;
    }
    const Vec np = normal(p);
    T lam_p = T(0);
    for (;;) {
      ++out.iterations;
      std::array<T, 3> r{};
      solveGram(np, r);
      Vec z = np;  // np's part orthogonal to the active normals
      for (int i = 0; i < q; ++i) z -= r[static_cast<std::size_t>(i)] * normal(act[static_cast<std::size_t>(i)]);
      const bool dependent = z.squaredNorm() <= T(64) * std::numeric_limits<T>::epsilon() * np.squaredNorm();
      // The dual step: the first active multiplier that would reach zero.
      int k = -1;
      T t_dual = std::numeric_limits<T>::infinity();
      for (int i = 0; i < q; ++i) {
        const T ri = r[static_cast<std::size_t>(i)];
        if (ri > T(0) && lam[static_cast<std::size_t>(i)] / ri < t_dual) {
          t_dual = lam[static_cast<std::size_t>(i)] / ri;
          k = i;
        }
      }
      const T t_primal = dependent ? std::numeric_limits<T>::infinity() : (np.dot(u) - bound(p)) / z.squaredNorm();
      if (dependent && k < 0) {
        out.u = u;
        return out;  // p cannot be met together with the active constraints: infeasible
      }
      const T t = std::min(t_dual, t_primal);
      if (!dependent) u -= t * z;
      for (int i = 0; i < q; ++i) lam[static_cast<std::size_t>(i)] -= t * r[static_cast<std::size_t>(i)];
      lam_p += t;
      if (t_primal <= t_dual) {  // the full step: p becomes active
        act[static_cast<std::size_t>(q)] = p;
        lam[static_cast<std::size_t>(q)] = lam_p;
        ++q;
        break;
      }
      // The partial step: drop constraint k and try p again.
      for (int i = k; i + 1 < q; ++i) {
        act[static_cast<std::size_t>(i)] = act[static_cast<std::size_t>(i + 1)];
        lam[static_cast<std::size_t>(i)] = lam[static_cast<std::size_t>(i + 1)];
      }
      --q;
    }
  }
  out.u = u;
  return out;  // not reached for a well-posed problem: reported as infeasible
}

}  // namespace keepout
