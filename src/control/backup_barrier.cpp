// The backup barrier h(x, t) of one harbour and its rows' terms
// (docs/safety.md, S10 "The barrier" and "The rows"): pi_H's trajectory from
// x in RK4 steps with the derivatives in omega(0) (duals), each cone's
// margin and its tau-derivative at every step, the smallest between two
// steps from their cubic Hermite interpolant, and the terminal term. The
// cones ride along the horizon by recurrence (one rotation per step).

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

#include "backup_dual.hpp"
#include "keepout/control/backup_filter.hpp"
#include "keepout/tolerances.hpp"

namespace keepout {
namespace {

using detail::D3;
using detail::QuatS;
using detail::V3;

Vec3 valueOf(const V3<D3>& v) { return {v.x.v, v.y.v, v.z.v}; }
/// The 3x3 derivative of v in omega(0): row r is component r's gradient.
Mat3 jacobianOf(const V3<D3>& v) {
  Mat3 S;
  S << v.x.d[0], v.x.d[1], v.x.d[2], v.y.d[0], v.y.d[1], v.y.d[2], v.z.d[0], v.z.d[1], v.z.d[2];
  return S;
}

/// The smallest value on (0, 1] of the cubic Hermite interpolant of m
/// between two samples H apart (values m0, m1, tau-slopes d0, d1), and where.
void hermiteMin(double m0, double d0, double m1, double d1, double H, double& m_min, double& s_min) {
  const double a1 = H * d0, a2 = -3.0 * m0 - 2.0 * H * d0 + 3.0 * m1 - H * d1, a3 = 2.0 * m0 + H * d0 - 2.0 * m1 + H * d1;
  m_min = m1;
  s_min = 1.0;
  // p'(s) = a1 + 2 a2 s + 3 a3 s^2: its roots in (0, 1).
  const double A = 3.0 * a3, B = 2.0 * a2, C = a1;
  double roots[2];
  int n = 0;
  if (std::abs(A) <= 1e-14 * (std::abs(B) + std::abs(C))) {
    if (B != 0.0) roots[n++] = -C / B;
  } else {
    const double disc = B * B - 4.0 * A * C;
    if (disc >= 0.0) {
      const double q = -0.5 * (B + std::copysign(std::sqrt(disc), B));
      roots[n++] = q / A;
      if (q != 0.0) roots[n++] = C / q;
    }
  }
  for (int k = 0; k < n; ++k) {  // n <= 2
    const double s = roots[k];
    if (!(s > 0.0 && s < 1.0)) continue;
    const double p = m0 + s * (a1 + s * (a2 + s * a3));
    if (p < m_min) {
      m_min = p;
      s_min = s;
    }
  }
}

/// One cone's margin at one sample: value, tau-slope, and their gradients
/// in b_N and in its rate b_N' (b unit: the tangent parts are what count).
struct MarginSample {
  double m = 0.0, dm = 0.0;
  Vec3 m_b = Vec3::Zero();      // dm / db
  Vec3 dm_b = Vec3::Zero();     // d(dm/dtau) / db
  Vec3 dm_bdot = Vec3::Zero();  // d(dm/dtau) / db'
};

MarginSample marginAt(const Vec3& b, const Vec3& b_dot, const Vec3& y, const Vec3& y_dot, double loss,
                      double loss_rate) {
  const double c = b.dot(y);
  const double s = b.cross(y).norm();
  const double sf = std::max(s, tol::kBackupAxisSin);
  const double num = b_dot.dot(y) + b.dot(y_dot);  // d(cos angle)/dtau
  MarginSample out;
  out.m = std::atan2(s, c) - loss;
  out.dm = -num / sf - loss_rate;
  out.m_b = -(y - c * b) / sf;
  // d(-num/s)/db with s = sqrt(1 - c^2): -y'/s - num c y / s^3.
  out.dm_b = -y_dot / sf - (num * c / (sf * sf * sf)) * y;
  out.dm_bdot = -y / sf;
  return out;
}

/// The gradient in omega(0) of the Hermite interpolant's value at s of two
/// samples H apart (the envelope theorem: at an interior minimum the
/// interpolant's own s-derivative vanishes).
Vec3 hermiteGradient(const MarginSample& a, const Mat3& Sb_a, const Mat3& Sd_a, const MarginSample& b, const Mat3& Sb_b,
                     const Mat3& Sd_b, double s, double H) {
  const double s2 = s * s, s3 = s2 * s;
  const double h00 = 2.0 * s3 - 3.0 * s2 + 1.0, h10 = s3 - 2.0 * s2 + s, h01 = -2.0 * s3 + 3.0 * s2, h11 = s3 - s2;
  const Vec3 gm_a = Sb_a.transpose() * a.m_b, gd_a = Sb_a.transpose() * a.dm_b + Sd_a.transpose() * a.dm_bdot;
  const Vec3 gm_b = Sb_b.transpose() * b.m_b, gd_b = Sb_b.transpose() * b.dm_b + Sd_b.transpose() * b.dm_bdot;
  return h00 * gm_a + (H * h10) * gd_a + h01 * gm_b + (H * h11) * gd_b;
}

}  // namespace

BackupFilter::Evaluation BackupFilter::evaluate(int k, const AttitudeState& x, double t) const {
  const BackupFilterConfig& cfg = p_.cfg;
  const detail::BackupLaw law{p_.J_B, p_.J_inv_B, p_.cones_N.boresight(0), cfg.harbours_N[static_cast<std::size_t>(k)],
                              cfg.k_p, cfg.k_d, p_.U_b, cfg.saturation_knee, p_.stored, H_N_};
  const Vec3& g = law.g_B;
  const int n_c = p_.cones_N.size();
  const double H = cfg.step;
  Evaluation ev;
  const Eigen::Quaterniond q0(x.R_NB);
  QuatS<D3> q{{q0.w()}, {q0.x()}, {q0.y()}, {q0.z()}};
  V3<D3> w{{x.omega_BN_B.x(), {1.0, 0.0, 0.0}}, {x.omega_BN_B.y(), {0.0, 1.0, 0.0}}, {x.omega_BN_B.z(), {0.0, 0.0, 1.0}}};
  {
    V3<double> wd{}, u{};
    detail::backupAccel(law, QuatS<double>{q0.w(), q0.x(), q0.y(), q0.z()},
                        V3<double>{x.omega_BN_B.x(), x.omega_BN_B.y(), x.omega_BN_B.z()}, wd, &u);
    ev.u_b = Vec3(u.x, u.y, u.z);
  }
  // Each cone where the prediction puts it at tau = 0, and its loss: theta,
  // the buffer and the prediction's error bound (S10, "The prediction").
  std::array<Vec3, kMaxCones> y;
  std::array<double, kMaxCones> s0{}, wdot_norm{};
  std::array<MarginSample, kMaxCones> prev;
  Mat3 Sb_prev = Mat3::Zero(), Sd_prev = Mat3::Zero();
  for (int i = 0; i < n_c; ++i) {
    const std::size_t ui = static_cast<std::size_t>(i);
    s0[ui] = t - p_.motion_time[ui];
    y[ui] = p_.cones_N[i].axisAt(s0[ui]);
    wdot_norm[ui] = p_.cones_N[i].axis_rate_dot.norm();
    ev.h_i[ui] = std::numeric_limits<double>::infinity();
  }
  const double c_T = p_.terminal.c_T, eps = p_.terminal.eps;
  const double stop_V = cfg.early_stop_fraction * c_T;
  const Vec3& dH = law.d_N;
  int j = 0;
  for (;; ++j) {  // j <= p_.steps <= limits::kBackupMaxSteps
    const double tau = j * H;
    const V3<D3> bD = detail::rotate(q, g, 1.0);  // b_N = R g
    const Vec3 b = valueOf(bD);
    const Mat3 Sb = jacobianOf(bD);
    const V3<D3> bdD = detail::rotate(q, detail::cross(w, V3<double>{g.x(), g.y(), g.z()}));  // b_N' = R (w x g)
    const Vec3 b_dot = valueOf(bdD);
    const Mat3 Sd = jacobianOf(bdD);
    const Vec3 wv(w.x.v, w.y.v, w.z.v);
    for (int i = 0; i < n_c; ++i) {
      const std::size_t ui = static_cast<std::size_t>(i);
      const ConeT<double>& c = p_.cones_N[i];
      const double s = s0[ui] + tau;
      const double loss = c.half_angle + s * (c.half_angle_rate + 0.5 * s * c.half_angle_accel) + cfg.buffer_rad +
                          s * s * (0.5 * wdot_norm[ui] + s * cfg.motion_jerk_bound / 6.0);
      const double loss_rate = c.half_angle_rate + s * c.half_angle_accel +
                               s * (wdot_norm[ui] + 0.5 * s * cfg.motion_jerk_bound);
      const MarginSample ms = marginAt(b, b_dot, y[ui], c.axis_rate.cross(y[ui]), loss, loss_rate);
      if (j == 0) {
        ev.h_i[ui] = ms.m;
        ev.dh_domega[ui] = Sb.transpose() * ms.m_b;
        ev.rate[ui] = ms.dm;
      } else {
        double m_min = 0.0, s_min = 0.0;  // hermiteMin's outputs
        hermiteMin(prev[ui].m, prev[ui].dm, ms.m, ms.dm, H, m_min, s_min);
        if (m_min < ev.h_i[ui]) {
          ev.h_i[ui] = m_min;
          ev.dh_domega[ui] = hermiteGradient(prev[ui], Sb_prev, Sd_prev, ms, Sb, Sd, s_min, H);
          ev.rate[ui] = 0.0;  // an interior minimum moves with the flow: h_i's rate along pi_H is zero
        }
      }
      prev[ui] = ms;
      y[ui] = p_.step_rot[ui] * y[ui];
    }
    Sb_prev = Sb;
    Sd_prev = Sd;
    const double V = 0.5 * wv.squaredNorm() + cfg.k_p * (1.0 - b.dot(dH)) - eps * dH.dot(b_dot);
    if (j == p_.steps || V <= stop_V) break;
    detail::backupStep(law, q, w, H);
  }
  ev.steps = j;
  // The terminal term h_T = (c_T - V) / (k_p sin Phi_T) at the last state.
  const V3<D3> bB = detail::rotate(q, dH, -1.0);
  const V3<D3> e = detail::cross(V3<double>{g.x(), g.y(), g.z()}, bB);
  const D3 c_phi = bB.x * g.x() + bB.y * g.y() + bB.z * g.z();
  const D3 V = 0.5 * detail::dot(w, w) + cfg.k_p * (1.0 + (-c_phi)) + (-eps) * detail::dot(w, e);
  const double scale = 1.0 / (cfg.k_p * std::sin(cfg.terminal_half_angle));
  const std::size_t uT = static_cast<std::size_t>(n_c);
  ev.h_i[uT] = (c_T - V.v) * scale;
  ev.dh_domega[uT] = -scale * Vec3(V.d[0], V.d[1], V.d[2]);
  ev.rate[uT] = 0.0;
  ev.h = ev.h_i[uT];
  ev.worst = n_c;
  for (int i = 0; i < n_c; ++i)
    if (ev.h_i[static_cast<std::size_t>(i)] < ev.h) {
      ev.h = ev.h_i[static_cast<std::size_t>(i)];
      ev.worst = i;
    }
  return ev;
}

}  // namespace keepout
