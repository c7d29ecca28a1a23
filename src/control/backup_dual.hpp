#pragma once
// The backup law pi_H and its RK4 step, on a scalar S that is double (the
// trajectory) or D3 (the trajectory with its derivatives in the three
// components of omega(0): forward-mode duals, docs/safety.md S10 "The
// rows"). Plain structs and inline arithmetic: the compiler keeps the duals
// in registers, with no allocation and no Eigen expression over a custom
// scalar.

#include <cmath>

#include "keepout/geometry/so3.hpp"

namespace keepout::detail {

/// A value with its derivatives along three directions.
struct D3 {
  double v = 0.0;
  double d[3] = {0.0, 0.0, 0.0};
};
inline double val(double a) { return a; }
inline double val(const D3& a) { return a.v; }
inline D3 operator+(const D3& a, const D3& b) { return {a.v + b.v, {a.d[0] + b.d[0], a.d[1] + b.d[1], a.d[2] + b.d[2]}}; }
inline D3 operator-(const D3& a, const D3& b) { return {a.v - b.v, {a.d[0] - b.d[0], a.d[1] - b.d[1], a.d[2] - b.d[2]}}; }
inline D3 operator-(const D3& a) { return {-a.v, {-a.d[0], -a.d[1], -a.d[2]}}; }
inline D3 operator*(const D3& a, const D3& b) {
  return {a.v * b.v, {a.d[0] * b.v + b.d[0] * a.v, a.d[1] * b.v + b.d[1] * a.v, a.d[2] * b.v + b.d[2] * a.v}};
}
inline D3 operator*(const D3& a, double k) { return {a.v * k, {a.d[0] * k, a.d[1] * k, a.d[2] * k}}; }
inline D3 operator*(double k, const D3& a) { return a * k; }
inline D3 operator+(const D3& a, double k) { return {a.v + k, {a.d[0], a.d[1], a.d[2]}}; }
inline D3 operator+(double k, const D3& a) { return a + k; }
/// 1 / a. Domain: a.v != 0.
inline D3 inv(const D3& a) {
  const double r = 1.0 / a.v, r2 = -r * r;
  return {r, {a.d[0] * r2, a.d[1] * r2, a.d[2] * r2}};
}
inline double inv(double a) { return 1.0 / a; }
/// sqrt(a). Domain: a.v > 0.
inline D3 sqrt(const D3& a) {
  const double s = std::sqrt(a.v), k = 0.5 / s;
  return {s, {a.d[0] * k, a.d[1] * k, a.d[2] * k}};
}
using std::sqrt;

template <typename S>
struct V3 {
  S x, y, z;
};
template <typename S>
struct QuatS {
  S w, x, y, z;
};
template <typename S>
inline V3<S> operator+(const V3<S>& a, const V3<S>& b) {
  return {a.x + b.x, a.y + b.y, a.z + b.z};
}
template <typename S>
inline V3<S> operator-(const V3<S>& a, const V3<S>& b) {
  return {a.x - b.x, a.y - b.y, a.z - b.z};
}
template <typename S, typename K>
inline V3<S> scale(const V3<S>& a, const K& k) {
  return {a.x * k, a.y * k, a.z * k};
}
template <typename S>
inline S dot(const V3<S>& a, const V3<S>& b) {
  return a.x * b.x + a.y * b.y + a.z * b.z;
}
template <typename S, typename U>
inline auto cross(const V3<S>& a, const V3<U>& b) -> V3<decltype(a.x * b.x)> {
  return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
template <typename S>
inline V3<S> mul(const Mat3& M, const V3<S>& v) {
  return {v.x * M(0, 0) + v.y * M(0, 1) + v.z * M(0, 2), v.x * M(1, 0) + v.y * M(1, 1) + v.z * M(1, 2),
          v.x * M(2, 0) + v.y * M(2, 1) + v.z * M(2, 2)};
}
/// R(q) v (sign = +1) or R(q)^T v (sign = -1) of a constant v:
/// v + 2 w (u x v) + 2 u x (u x v), with u -> -u for the transpose.
template <typename S>
inline V3<S> rotate(const QuatS<S>& q, const Vec3& v, double sign) {
  const V3<S> u{q.x * sign, q.y * sign, q.z * sign};
  const V3<S> t = scale(cross(u, V3<double>{v.x(), v.y(), v.z()}), 2.0);
  return V3<S>{v.x() + q.w * t.x, v.y() + q.w * t.y, v.z() + q.w * t.z} + cross(u, t);
}

/// R(q) v of a v that carries derivatives too.
template <typename S>
inline V3<S> rotate(const QuatS<S>& q, const V3<S>& v) {
  const V3<S> u{q.x, q.y, q.z};
  const V3<S> t = scale(cross(u, v), 2.0);
  return V3<S>{v.x + q.w * t.x, v.y + q.w * t.y, v.z + q.w * t.z} + cross(u, t);
}

/// pi_H's constants (S10, "The backup law").
struct BackupLaw {
  Mat3 J, J_inv;     // [kg*m^2], [1/(kg*m^2)]
  Vec3 g_B;          // the harbour sensor's boresight, body [-]
  Vec3 d_N;          // the harbour, inertial [-]
  double k_p, k_d;   // [1/s^2], [1/s]
  double U_b, knee;  // torque bound [N*m], identity below knee U_b [-]
  // With wheels the body's gyroscopic torque is omega x H_B, H_B = R^T H_N
  // the system's momentum (body and wheels), constant along the backup
  // (d = 0): u is the wheels' reaction torque (S10, "With wheels").
  bool stored = false;
  Vec3 H_N = Vec3::Zero();  // [N*m*s]
};

/// The C^1 saturation's factor m(n)/n: 1 below a = knee U, then
/// m = a + (U - a) x / (1 + x), x = (n - a) / (U - a): slope 1 at a, m -> U.
template <typename S>
inline S saturationFactor(const S& n, double U, double knee) {
  const double a = knee * U;
  const S x = (n + (-a)) * (1.0 / (U - a));
  return (a + (U - a) * x * inv(x + 1.0)) * inv(n);
}

/// pi_H's torque u_b and the body's acceleration under it (d = 0).
template <typename S>
inline void backupAccel(const BackupLaw& L, const QuatS<S>& q, const V3<S>& w, V3<S>& wdot, V3<S>* torque = nullptr) {
  const V3<S> b = rotate(q, L.d_N, -1.0);  // the harbour in the body
  const V3<S> e = cross(V3<double>{L.g_B.x(), L.g_B.y(), L.g_B.z()}, b);  // g x b, |e| = sin phi
  const V3<S> pd = scale(e, L.k_p) - scale(w, L.k_d);
  const V3<S> gyro = L.stored ? cross(w, rotate(q, L.H_N, -1.0)) : cross(w, mul(L.J, w));
  const V3<S> raw = gyro + mul(L.J, pd);
  const S n2 = dot(raw, raw);
  const double a = L.knee * L.U_b;
  if (val(n2) <= a * a) {  // unsaturated: J w' = raw - gyro = J pd
    wdot = pd;
    if (torque) *torque = raw;
    return;
  }
  const V3<S> u = scale(raw, saturationFactor(sqrt(n2), L.U_b, L.knee));
  wdot = mul(L.J_inv, u - gyro);
  if (torque) *torque = u;
}

template <typename S>
inline QuatS<S> quatRate(const QuatS<S>& q, const V3<S>& w) {  // q' = q (x) [0, w] / 2
  return {(q.x * w.x + q.y * w.y + q.z * w.z) * -0.5, (q.w * w.x + q.y * w.z - q.z * w.y) * 0.5,
          (q.w * w.y + q.z * w.x - q.x * w.z) * 0.5, (q.w * w.z + q.x * w.y - q.y * w.x) * 0.5};
}
template <typename S>
inline QuatS<S> axpy(const QuatS<S>& q, const QuatS<S>& d, double h) {
  return {q.w + d.w * h, q.x + d.x * h, q.y + d.y * h, q.z + d.z * h};
}

/// One RK4 step of (q, omega) under pi_H over h [s], q normalised after.
template <typename S>
inline void backupStep(const BackupLaw& L, QuatS<S>& q, V3<S>& w, double h) {
  V3<S> a1, a2, a3, a4;
  backupAccel(L, q, w, a1);
  const QuatS<S> d1 = quatRate(q, w);
  const QuatS<S> q2 = axpy(q, d1, 0.5 * h);
  const V3<S> w2 = w + scale(a1, 0.5 * h);
  backupAccel(L, q2, w2, a2);
  const QuatS<S> d2 = quatRate(q2, w2);
  const QuatS<S> q3 = axpy(q, d2, 0.5 * h);
  const V3<S> w3 = w + scale(a2, 0.5 * h);
  backupAccel(L, q3, w3, a3);
  const QuatS<S> d3 = quatRate(q3, w3);
  const QuatS<S> q4 = axpy(q, d3, h);
  const V3<S> w4 = w + scale(a3, h);
  backupAccel(L, q4, w4, a4);
  const QuatS<S> d4 = quatRate(q4, w4);
  const double k = h / 6.0;
  const QuatS<S> qn{q.w + (d1.w + d2.w * 2.0 + d3.w * 2.0 + d4.w) * k, q.x + (d1.x + d2.x * 2.0 + d3.x * 2.0 + d4.x) * k,
                   q.y + (d1.y + d2.y * 2.0 + d3.y * 2.0 + d4.y) * k, q.z + (d1.z + d2.z * 2.0 + d3.z * 2.0 + d4.z) * k};
  const S r = inv(sqrt(qn.w * qn.w + qn.x * qn.x + qn.y * qn.y + qn.z * qn.z));
  q = {qn.w * r, qn.x * r, qn.y * r, qn.z * r};
  w = w + scale(a1 + scale(a2, 2.0) + scale(a3, 2.0) + a4, k);
}

}  // namespace keepout::detail
