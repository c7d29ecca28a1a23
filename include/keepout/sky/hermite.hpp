#pragma once
// Hermite interpolation of a vector between two knots (docs/theory.md, SK9),
// held in the power basis of tau = (t - t0)/h in [0, 1], with the
// coefficients of the first and second time derivatives formed at the fit,
// so that an evaluation is three Horner sums and nothing else:
//   cubic    from the values and first derivatives at both knots (the Sun
//            and the Moon: ERFA gives position and velocity); error
//            h^4/384 max|x''''|, C1 across knots;
//   quintic  from values, first and second derivatives (the per-step sky);
//            error h^6/46080 max|x^(6)|, C2 across knots.
// V is a fixed-size Eigen column vector: Vec3, or the per-step sky's stacked
// vector (sky_model.hpp), which Eigen evaluates in packed SIMD.

#include "keepout/geometry/so3.hpp"

namespace keepout::sky {

/// Value and first two time derivatives of an interpolant.
template <typename V>
struct Jet {
  V x = V::Zero();    // [unit]
  V dx = V::Zero();   // [unit/s]
  V ddx = V::Zero();  // [unit/s^2]
};

/// The cubic Hermite interpolant on [t0, t0 + h].
template <typename V>
struct CubicHermite {
  double t0 = 0;     // [s]
  double inv_h = 0;  // [1/s]
  V c[4];            // x(tau) = sum c_k tau^k [unit]
  V d1[3];           // dx/dt = sum d1_k tau^k [unit/s]
  V d2[2];           // d2x/dt2 = sum d2_k tau^k [unit/s^2]

  CubicHermite() {
    for (V& v : c) v.setZero();
    for (V& v : d1) v.setZero();
    for (V& v : d2) v.setZero();
  }

  /// Domain: h > 0, every vector finite.
  static CubicHermite fit(double t0, double h, const V& x0, const V& v0, const V& x1, const V& v1) {
    CubicHermite s;
    s.t0 = t0;
    s.inv_h = 1.0 / h;
    const V d = x1 - x0;
    s.c[0] = x0;
    s.c[1] = h * v0;
    s.c[2] = 3.0 * d - h * (2.0 * v0 + v1);
    s.c[3] = -2.0 * d + h * (v0 + v1);
    for (int k = 0; k < 3; ++k) s.d1[k] = ((k + 1) * s.inv_h) * s.c[k + 1];
    for (int k = 0; k < 2; ++k) s.d2[k] = ((k + 1) * (k + 2) * s.inv_h * s.inv_h) * s.c[k + 2];
    return s;
  }

  /// Domain: t finite (outside [t0, t0 + h] the cubic extrapolates).
  Jet<V> eval(double t) const {
    const double u = (t - t0) * inv_h;
    Jet<V> j;
    j.x = c[0] + u * (c[1] + u * (c[2] + u * c[3]));
    j.dx = d1[0] + u * (d1[1] + u * d1[2]);
    j.ddx = d2[0] + u * d2[1];
    return j;
  }
};

/// The quintic Hermite interpolant on [t0, t0 + h].
template <typename V>
struct QuinticHermite {
  double t0 = 0;     // [s]
  double inv_h = 0;  // [1/s]
  V c[6];            // [unit]
  V d1[5];           // [unit/s]
  V d2[4];           // [unit/s^2]

  QuinticHermite() {
    for (V& v : c) v.setZero();
    for (V& v : d1) v.setZero();
    for (V& v : d2) v.setZero();
  }

  /// Domain: h > 0, every vector finite.
  static QuinticHermite fit(double t0, double h, const Jet<V>& k0, const Jet<V>& k1) {
    QuinticHermite s;
    s.t0 = t0;
    s.inv_h = 1.0 / h;
    const V d = k1.x - k0.x;
    const V V0 = h * k0.dx, V1 = h * k1.dx;
    const V A0 = (h * h) * k0.ddx, A1 = (h * h) * k1.ddx;
    s.c[0] = k0.x;
    s.c[1] = V0;
    s.c[2] = 0.5 * A0;
    s.c[3] = 10.0 * d - 6.0 * V0 - 4.0 * V1 - 0.5 * (3.0 * A0 - A1);
    s.c[4] = -15.0 * d + 8.0 * V0 + 7.0 * V1 + 0.5 * (3.0 * A0 - 2.0 * A1);
    s.c[5] = 6.0 * d - 3.0 * (V0 + V1) - 0.5 * (A0 - A1);
    for (int k = 0; k < 5; ++k) s.d1[k] = ((k + 1) * s.inv_h) * s.c[k + 1];
    for (int k = 0; k < 4; ++k) s.d2[k] = ((k + 1) * (k + 2) * s.inv_h * s.inv_h) * s.c[k + 2];
    return s;
  }

  /// Domain: t finite (outside [t0, t0 + h] the quintic extrapolates).
  void eval(double t, Jet<V>& j) const {
    const double u = (t - t0) * inv_h;
    j.x = c[0] + u * (c[1] + u * (c[2] + u * (c[3] + u * (c[4] + u * c[5]))));
    j.dx = d1[0] + u * (d1[1] + u * (d1[2] + u * (d1[3] + u * d1[4])));
    j.ddx = d2[0] + u * (d2[1] + u * (d2[2] + u * d2[3]));
  }
};

}  // namespace keepout::sky
