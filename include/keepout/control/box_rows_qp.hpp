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
// Two cases end before the iteration: a row that no point of the box meets
// (infeasible), and a single row, solved in closed form.
// Deterministic (ties go to the lower index), and it never allocates. The
// helpers of detail each have one caller; the refactorisation after a drop,
// a rare branch, stays out of line, so that its inlined copy does not take
// the common path's registers.

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

#include "keepout/geometry/so3.hpp"
#include "keepout/limits.hpp"
#include "keepout/platform.hpp"
#include "keepout/tolerances.hpp"

namespace keepout {

template <typename T>
struct BoxRowsQpResult {
  Vec3T<T> u = Vec3T<T>::Zero();  // the minimiser; when infeasible, the last iterate
  bool feasible = false;          // false: no point meets every constraint (to tol)
  int iterations = 0;             // steps of the active set: constraints added or dropped
  int additions = 0;              // the outer steps that added a constraint (< the cap of limits.hpp)
};

namespace detail {

// The same projection with one row n . u <= bn (|n| = 1), which most active
// filter steps have. Its KKT point is u(l) = clamp(u0 - l n) with l >= 0,
// and f(l) = n . u(l) - bn is continuous, non-increasing and piecewise
// linear, with a kink where a component reaches a face of the box: the
// answer is clamp(u0) when f(0) <= tol, else the root of f, exact on the
// segment that holds it. At most six kinks, so no iteration count to bound.
template <typename T>
BoxRowsQpResult<T> projectOntoBoxAndRow(const Vec3T<T>& u0, const Vec3T<T>& U, const Vec3T<T>& n, T bn, T tol) {
  using Vec = Vec3T<T>;
  BoxRowsQpResult<T> out;
  const auto at = [&](T l) { return Vec((u0 - l * n).cwiseMax(-U).cwiseMin(U)); };
  out.u = at(T(0));
  T f_prev = n.dot(out.u) - bn;
  out.iterations = 1;
  if (f_prev <= tol) {
    out.feasible = true;
    return out;
  }
  // u0 and u0 - f(0) n both in the box: so is the segment between them, where
  // u(l) = u0 - l n and f falls at slope |n|^2 = 1, so l = f(0) is the root.
  const Vec u_root = u0 - f_prev * n;
  if ((u0.cwiseAbs().array() <= U.array()).all() && (u_root.cwiseAbs().array() <= U.array()).all()) {
    out.u = u_root;
    out.feasible = true;
    return out;
  }
  // The kinks l > 0, in increasing order (insertion sort of at most six).
  std::array<T, limits::kBoxFaces> kink;
  int n_k = 0;
  for (int k = 0; k < 3; ++k) {
    if (n[k] == T(0)) continue;
    const T inv_n = T(1) / n[k];
    for (const T face : {-U[k], U[k]}) {
      const T l = (u0[k] - face) * inv_n;
      if (!(l > T(0))) continue;
      int j = n_k++;
      for (; j > 0 && kink[static_cast<std::size_t>(j - 1)] > l; --j)
        kink[static_cast<std::size_t>(j)] = kink[static_cast<std::size_t>(j - 1)];
      kink[static_cast<std::size_t>(j)] = l;
    }
  }
  T l_prev = T(0);
  for (int j = 0; j < n_k; ++j) {
    const T l = kink[static_cast<std::size_t>(j)];
    const Vec u = at(l);
    const T f = n.dot(u) - bn;
    if (f <= T(0)) {
      // f is linear on [l_prev, l]: its root, and the point there.
      out.u = at(l_prev + (l - l_prev) * (f_prev / (f_prev - f)));
      out.feasible = true;
      return out;
    }
    l_prev = l;
    f_prev = f;
    out.u = u;
  }
  // Past the last kink every component with n_k != 0 sits on a face: f is
  // constant, and the row is met only to within tol, or not at all.
  out.feasible = f_prev <= tol;
  return out;
}


// The constraints c . u <= bnd of the projection: 0..5 the box (+e_k . u <=
// U_k, then -e_k . u <= U_k), then the rows, each scaled to a unit normal so
// that violations are distances. The counts (how many are set, how many
// are active) stay in the callers' locals, which the compiler keeps in
// registers.
template <typename T, int MaxC>
struct QpConstraints {
  std::array<Vec3T<T>, MaxC> nrm;
  std::array<T, MaxC> bnd;
};

// The rows after the box's faces, as unit normals: how many constraints
// there are then, or -1 when a row is met by no point of the box (the
// problem is infeasible before it starts).
template <typename T, int MaxRows, int MaxC>
KEEPOUT_ALWAYS_INLINE int unitRows(const Vec3T<T>& U, const std::array<Vec3T<T>, MaxRows>& a,
                                   const std::array<T, MaxRows>& b, int m, T tol, QpConstraints<T, MaxC>& c) {
  const Vec3T<T> U_tol = U.array() + tol;
  int n_c = limits::kBoxFaces;
  for (int j = 0; j < m; ++j) {  // m <= MaxRows
    const T len = a[static_cast<std::size_t>(j)].norm();
    if (!(len > T(0))) {
      if (b[static_cast<std::size_t>(j)] < T(0)) return -1;  // 0 <= b_j fails for every u
      continue;
    }
    const T inv_len = T(1) / len;
    const Vec3T<T> n = inv_len * a[static_cast<std::size_t>(j)];
    const T bn = inv_len * b[static_cast<std::size_t>(j)];
    // A row that no point of the box meets, even with the tolerance on both:
    // min over |u_k| <= U_k + tol of n . u is -|n| . U - tol |n|_1. The
    // iteration would end infeasible too; this ends it before it starts.
    if (n.cwiseAbs().dot(U_tol) + bn + tol < T(0)) return -1;
    c.nrm[static_cast<std::size_t>(n_c)] = n;
    c.bnd[static_cast<std::size_t>(n_c)] = bn;
    ++n_c;
  }
  for (int k = 0; k < limits::kBoxFaces; ++k) {
    c.nrm[static_cast<std::size_t>(k)] = (k < 3 ? T(1) : T(-1)) * Vec3T<T>::Unit(k % 3);
    c.bnd[static_cast<std::size_t>(k)] = U[k % 3];
  }
  return n_c;
}

// The most violated of the n_c constraints not active, by more than tol; -1 if none.
template <typename T, int MaxC>
KEEPOUT_ALWAYS_INLINE int mostViolated(const QpConstraints<T, MaxC>& c, int n_c, const bool* active, const Vec3T<T>& u,
                                       T tol) {
  int p = -1;
  T worst = tol;
  const int n = std::min(n_c, MaxC);  // = n_c; the bound the compiler reads, which unrolls a small scan
  for (int k = 0; k < n; ++k) {
    if (active[k]) continue;
    const T viol = c.nrm[static_cast<std::size_t>(k)].dot(u) - c.bnd[static_cast<std::size_t>(k)];
    if (viol > worst) {
      worst = viol;
      p = k;
    }
  }
  return p;
}

// The active normals N = Q R anew, Q orthonormal columns and R upper
// triangular, from the q active constraints act (after a drop).
template <typename T, std::size_t N>
KEEPOUT_NOINLINE void factorActive(const std::array<Vec3T<T>, N>& nrm, const std::array<int, 3>& act, int q,
                                   Eigen::Matrix<T, 3, 3>& Q, Eigen::Matrix<T, 3, 3>& R) {
  for (int i = 0; i < q; ++i) {
    Vec3T<T> v = nrm[static_cast<std::size_t>(act[static_cast<std::size_t>(i)])];
    for (int j = 0; j < i; ++j) {
      R(j, i) = Q.col(j).dot(v);
      v -= R(j, i) * Q.col(j);
    }
    R(i, i) = v.norm();
    Q.col(i) = v / R(i, i);
  }
}

// The step direction for adding the normal np: qt = Q^T np, z = np - Q qt
// (np's part orthogonal to the active normals) and r = (N^T N)^-1 N^T np.
template <typename T>
inline void stepDirection(const Vec3T<T>& np, int q, const Eigen::Matrix<T, 3, 3>& Q, const Eigen::Matrix<T, 3, 3>& R,
                          Vec3T<T>& qt, Vec3T<T>& z, std::array<T, 3>& r) {
  qt = Vec3T<T>::Zero();
  z = np;
  for (int i = 0; i < q; ++i) {
    qt[i] = Q.col(i).dot(np);
    z -= qt[i] * Q.col(i);
  }
  r = {};
  for (int i = q - 1; i >= 0; --i) {
    T acc = qt[i];
    for (int j = i + 1; j < q; ++j) acc -= R(i, j) * r[static_cast<std::size_t>(j)];
    r[static_cast<std::size_t>(i)] = acc / R(i, i);
  }
}

}  // namespace detail

/// Domain: U_k > 0 finite, m <= MaxRows, finite a_j and b_j, tol > 0 (the
/// violation a constraint may keep, as a distance [units of u]).
template <typename T, int MaxRows>
BoxRowsQpResult<T> solveBoxRowsQp(const Vec3T<T>& u0, const Vec3T<T>& U, const std::array<Vec3T<T>, MaxRows>& a,
                                  const std::array<T, MaxRows>& b, int m, T tol) {
  using Vec = Vec3T<T>;
  constexpr int kMax = limits::kBoxFaces + MaxRows;
  BoxRowsQpResult<T> out;
  detail::QpConstraints<T, kMax> c;
  const int n_c = detail::unitRows<T, MaxRows, kMax>(U, a, b, m, tol, c);
  if (n_c < 0) return out;
  if (n_c == limits::kBoxFaces + 1)
    return detail::projectOntoBoxAndRow<T>(u0, U, c.nrm[limits::kBoxFaces], c.bnd[limits::kBoxFaces], tol);
  const T dependence = T(tol::kBoxRowsQpDependence) * std::numeric_limits<T>::epsilon();
  Vec u = u0;
  std::array<int, 3> act{};  // the q active constraints (at most three in R^3)
  std::array<T, 3> lam{};    // their multipliers (>= 0)
  int q = 0;
  Eigen::Matrix<T, 3, 3> Q, R;  // the active normals N = Q R
  bool active[kMax] = {};
  for (; out.additions < limits::kBoxRowsQpAdditionsPerConstraint * kMax; ++out.additions) {
    const int p = detail::mostViolated<T, kMax>(c, n_c, active, u, tol);
    if (p < 0) {
      out.u = u;
      out.feasible = true;
      return out;
    }
    const Vec& np = c.nrm[static_cast<std::size_t>(p)];
    T lam_p = T(0);
    // Each partial step drops a constraint, and with none active the step is
    // full: at most q + 1 <= kBoxRowsQpStepsPerAddition steps.
    for (int step = 0; step < limits::kBoxRowsQpStepsPerAddition; ++step) {
      ++out.iterations;
      Vec qt, z;
      std::array<T, 3> r;
      detail::stepDirection<T>(np, q, Q, R, qt, z, r);
      const T z2 = z.squaredNorm();
      const bool dependent = z2 <= dependence || q == 3;  // three active normals span R^3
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
      if (dependent && k < 0) break;  // p cannot be met together with the active constraints
      const T t_primal =
          dependent ? std::numeric_limits<T>::infinity() : (np.dot(u) - c.bnd[static_cast<std::size_t>(p)]) / z2;
      const T t = std::min(t_dual, t_primal);
      if (!dependent) u -= t * z;
      for (int i = 0; i < q; ++i) lam[static_cast<std::size_t>(i)] -= t * r[static_cast<std::size_t>(i)];
      lam_p += t;
      if (t_primal <= t_dual || k < 0) {  // the full step: p becomes active
        act[static_cast<std::size_t>(q)] = p;
        lam[static_cast<std::size_t>(q)] = lam_p;
        active[p] = true;
        for (int j = 0; j < q; ++j) R(j, q) = qt[j];
        R(q, q) = std::sqrt(z2);
        Q.col(q) = z / R(q, q);
        ++q;
        break;
      }
      // The partial step: drop constraint k, refactor, and try p again.
      active[act[static_cast<std::size_t>(k)]] = false;
      for (int i = k; i + 1 < q; ++i) {
        act[static_cast<std::size_t>(i)] = act[static_cast<std::size_t>(i + 1)];
        lam[static_cast<std::size_t>(i)] = lam[static_cast<std::size_t>(i + 1)];
      }
      --q;
      detail::factorActive<T>(c.nrm, act, q, Q, R);
    }
    if (!active[p]) break;  // infeasible (or, not reached, the steps' bound)
  }
  out.u = u;
  return out;  // infeasible, or the additions' cap reached (not for a well-posed problem): reported as infeasible
}

}  // namespace keepout
