// The backup filter's construction and step (docs/safety.md, S10): the
// terminal set's constants and checks, the cones' motion, and apply():
// the barrier of the harbour in use (the others every few steps), one row
// per cone near its edge and one for S, the box-and-rows projection, and
// the backup's torque where no torque meets the rows.

#include "keepout/control/backup_filter.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <numbers>

#include "keepout/control/box_rows_qp.hpp"
#include "keepout/tolerances.hpp"

namespace keepout {
namespace {

/// exp(h w^) by Rodrigues' formula (the identity for w = 0).
Mat3 rotationOver(const Vec3& w, double h) {
  const double a = w.norm() * h;
  if (!(a != 0.0)) return Mat3::Identity();
  return Eigen::AngleAxisd(a, w.normalized()).toRotationMatrix();
}

/// V's decrease bound on S's boundary along direction a (S10): with
/// (|omega|, |e|) = r (cos a, sin a) and r >= r_min(a) = sqrt(c_T / p(a)),
/// dV/dt <= -r (r q(a) - delta_bar l(a)); returns r_min (r_min q - delta_bar l),
/// or -inf where q(a) <= 0 (a larger r does not help there).
double decreaseAlong(double a, double k_p, double k_d, double eps, double c_T, double delta_bar) {
  const double w = std::cos(a), s = std::sin(a);
  const double p = 0.5 * w * w + k_p * s * s + eps * w * s;  // V <= r^2 p on phi <= pi/2
  const double q = (k_d - 2.0 * eps) * w * w - eps * k_d * w * s + eps * k_p * s * s;
  const double l = w + eps * s;
  if (!(q > 0.0)) return -std::numeric_limits<double>::infinity();
  const double r = std::sqrt(c_T / p);
  return r * (r * q - delta_bar * l);
}

}  // namespace

BackupTerminalSet BackupFilter::terminalSet(double k_p, double k_d, double terminal_half_angle, double lambda_min,
                                            double lambda_max, double d_bar, double momentum_bound) {
  const double delta_bar = d_bar / lambda_min;  // |J^-1 d| <= d_bar / lambda_min [rad/s^2]
  const double eps_max = std::min(0.5 * k_d, std::sqrt(k_p));
  BackupTerminalSet best;
  best.invariance = -std::numeric_limits<double>::infinity();
  for (int c = 0; c < limits::kBackupEpsCandidates; ++c) {
    BackupTerminalSet s;
    s.eps = eps_max * (c + 0.5) / limits::kBackupEpsCandidates;
    s.c_T = (k_p - s.eps * s.eps) * (1.0 - std::cos(terminal_half_angle));
    s.invariance = std::numeric_limits<double>::infinity();
    for (int k = 0; k < limits::kBackupTerminalGrid; ++k) {
      const double a = 0.5 * std::numbers::pi * k / (limits::kBackupTerminalGrid - 1);
      s.invariance = std::min(s.invariance, decreaseAlong(a, k_p, k_d, s.eps, s.c_T, delta_bar));
    }
    // S lies in {z^T M z / 2 <= c_T}, z = (|omega|, |e|), M = [1 -eps; -eps k_p]:
    // max c.z there is sqrt(2 c_T c^T M^-1 c).
    const double det = k_p - s.eps * s.eps;
    const double w2 = 2.0 * s.c_T * k_p / det;  // the largest |omega|^2
    const double pd2 = 2.0 * s.c_T * (k_p * k_d * k_d + 2.0 * s.eps * k_d * k_p + k_p * k_p) / det;
    s.rate_peak = std::sqrt(w2);
    const double gyro = momentum_bound >= 0.0 ? s.rate_peak * momentum_bound : 0.5 * (lambda_max - lambda_min) * w2;
    s.torque_peak = gyro + lambda_max * std::sqrt(pd2);
    if (s.invariance > best.invariance) best = s;
  }
  return best;
}

Result<BackupFilter> BackupFilter::make(const BackupFilterConfig& cfg, const ConeSet& cones_N, const Mat3& inertia_B,
                                        const BrakingEnvelope& env) {
  if (cfg.n_harbours < 1 || cfg.n_harbours > limits::kMaxHarbours)
    return Error{ErrorCode::InvalidArgument, "the backup filter needs 1 to 4 harbours"};
  for (int k = 0; k < cfg.n_harbours; ++k) {
    const Vec3& d = cfg.harbours_N[static_cast<std::size_t>(k)];
    if (!d.allFinite() || std::abs(d.norm() - 1.0) > tol::kUnitNorm)
      return Error{ErrorCode::InvalidArgument, "a harbour must be a finite unit inertial direction"};
  }
  if (!(cfg.k_p > 0.0 && cfg.k_d > 0.0 && std::isfinite(cfg.k_p) && std::isfinite(cfg.k_d)))
    return Error{ErrorCode::InvalidArgument, "the backup's gains k_p and k_d must be positive and finite"};
  if (!(cfg.torque_fraction > 0.0 && cfg.torque_fraction <= 1.0) ||
      !(cfg.saturation_knee > 0.0 && cfg.saturation_knee < 1.0))
    return Error{ErrorCode::InvalidArgument, "torque_fraction must be in (0, 1] and saturation_knee in (0, 1)"};
  if (!(cfg.terminal_half_angle > 0.0 && cfg.terminal_half_angle <= 0.5 * std::numbers::pi))
    return Error{ErrorCode::InvalidArgument, "terminal_half_angle must be in (0, pi/2] rad"};
  if (!(cfg.step > 0.0 && cfg.horizon >= cfg.step && std::isfinite(cfg.horizon)))
    return Error{ErrorCode::InvalidArgument, "the backup's horizon must be finite and at least one step > 0"};
  const double n_steps = std::round(cfg.horizon / cfg.step);
  if (std::abs(n_steps * cfg.step - cfg.horizon) > tol::kStepCount * cfg.horizon || n_steps > limits::kBackupMaxSteps)
    return Error{ErrorCode::InvalidArgument, "the backup's horizon must be a whole number of steps, at most 256"};
  if (!(cfg.alpha > 0.0 && cfg.buffer_rad >= 0.0 && cfg.row_activation > 0.0 && cfg.row_margin_torque >= 0.0 &&
        cfg.motion_jerk_bound >= 0.0 && cfg.early_stop_fraction >= 0.0 && cfg.early_stop_fraction < 1.0 &&
        cfg.harbour_recheck_steps >= 1 && cfg.momentum_bound >= 0.0))
    return Error{ErrorCode::InvalidArgument,
                 "alpha and row_activation must be > 0; buffer, row margin and jerk bound >= 0; "
                 "early_stop_fraction in [0, 1); harbour_recheck_steps >= 1; momentum_bound >= 0"};
  for (int i = 0; i < cones_N.size(); ++i)
    if (cones_N[i].sensor != 0)
      return Error{ErrorCode::Unsupported, "the backup filter keeps the cones of sensor 0 (the harbour sensor) only"};
  if (!inertia_B.allFinite() || (inertia_B - inertia_B.transpose()).norm() > tol::kInertiaSymmetry * inertia_B.norm())
    return Error{ErrorCode::InvalidArgument, "the inertia must be finite and symmetric"};
  const Eigen::SelfAdjointEigenSolver<Mat3> eig(inertia_B);
  const Vec3& lambda = eig.eigenvalues();
  if (!(lambda.minCoeff() > 0.0)) return Error{ErrorCode::InvalidArgument, "the inertia must be positive-definite"};
  if (!env.max_torque_B.allFinite() || !(env.max_torque_B.minCoeff() > 0.0) || !(env.guaranteedBrake() > 0.0))
    return Error{ErrorCode::InvalidArgument, "the backup filter needs a finite box with every U_k > d_bar >= 0"};
  BackupFilter f;
  detail::BackupParams& p = f.p_;
  p.cfg = cfg;
  p.cones_N = cones_N;
  p.J_B = inertia_B;
  p.J_inv_B = inertia_B.inverse();
  p.box = env.max_torque_B;
  p.d_bar = env.disturbance_bound;
  p.U_b = cfg.torque_fraction * env.guaranteedBrake();
  p.steps = static_cast<int>(n_steps);
  p.stored = env.stored_momentum;
  p.terminal = terminalSet(cfg.k_p, cfg.k_d, cfg.terminal_half_angle, lambda.minCoeff(), lambda.maxCoeff(), p.d_bar,
                           p.stored ? cfg.momentum_bound : -1.0);
  if (!(p.terminal.invariance > 0.0))
    return Error{ErrorCode::Unsupported,
                 "the backup's terminal set is not invariant against d_bar: raise k_p or k_d, or widen "
                 "terminal_half_angle"};
  if (!(p.terminal.torque_peak <= cfg.saturation_knee * p.U_b))
    return Error{ErrorCode::Unsupported,
                 "the backup's terminal set asks for more torque than its saturation knee: lower k_p, k_d or "
                 "terminal_half_angle"};
  for (int i = 0; i < cones_N.size(); ++i)
    p.step_rot[static_cast<std::size_t>(i)] = rotationOver(cones_N[i].axis_rate, cfg.step);
  return f;
}

Status BackupFilter::setMotion(int i, const ConeMotion& m, double t) {
  if (!std::isfinite(t)) return Error{ErrorCode::InvalidArgument, "a cone's motion needs a finite time"};
  const Status s = p_.cones_N.setMotion(i, m);
  if (!s) return s;
  p_.motion_time[static_cast<std::size_t>(i)] = t;
  p_.step_rot[static_cast<std::size_t>(i)] = rotationOver(p_.cones_N[i].axis_rate, p_.cfg.step);
  return Status::success();
}

BackupStep BackupFilter::apply(const AttitudeState& x, const Vec3& tau_nom_B, double t) {
  const BackupFilterConfig& cfg = p_.cfg;
  Evaluation ev = evaluate(harbour_, x, t);
  BackupStep out;
  out.samples = ev.steps;
  // One other harbour in turn every harbour_recheck_steps, or all of them
  // now when this one fails: h = max over those evaluated, and the best
  // one's rows (a step evaluates two harbours at most while h >= 0).
  if (cfg.n_harbours > 1 && (++since_recheck_ >= cfg.harbour_recheck_steps || ev.h < 0.0)) {
    since_recheck_ = 0;
    const int active = harbour_;
    const int n_h = cfg.n_harbours;
    const int count = ev.h < 0.0 ? n_h - 1 : 1;
    for (int j = 0; j < count; ++j) {  // j < kMaxHarbours: the others of `active`, from the next in turn
      const int k = (active + 1 + (next_other_ + j) % (n_h - 1)) % n_h;
      const Evaluation other = evaluate(k, x, t);
      out.samples += other.steps;
      if (other.h > ev.h) {
        ev = other;
        harbour_ = k;
      }
    }
    next_other_ = (next_other_ + 1) % (n_h - 1);
  }
  const int n_c = p_.cones_N.size();
  out.harbour = harbour_;
  out.h = ev.h;
  out.h_terminal = ev.h_i[static_cast<std::size_t>(n_c)];
  for (int i = 0; i < n_c; ++i) out.h_cone[static_cast<std::size_t>(i)] = ev.h_i[static_cast<std::size_t>(i)];
  out.cone = ev.worst == n_c ? -1 : ev.worst;
  out.tau_backup_B = ev.u_b;
  out.viable = ev.h >= 0.0;
  const Vec3 u0 = tau_nom_B.cwiseMax(-p_.box).cwiseMin(p_.box);
  if (!out.viable) {
    out.tau_B = ev.u_b;
    out.backup_used = true;
    return out;
  }
  // dh_i/dt = rate_i + a_i . (u - u_b), a_i = J^-T dh_i/domega, kept >=
  // -alpha h_i + |a_i| (d_bar + nu): as -a_i . u <= -(...) (S10, "The rows").
  constexpr int kRows = kMaxCones + 1;
  std::array<Vec3, kRows> A;
  std::array<double, kRows> B{};
  int m = 0;
  for (int i = 0; i <= n_c; ++i) {  // n_c < kMaxCones + 1
    const std::size_t ui = static_cast<std::size_t>(i);
    if (!(ev.h_i[ui] < cfg.row_activation)) continue;
    const Vec3 a = p_.J_inv_B.transpose() * ev.dh_domega[ui];
    const double an = a.norm();
    if (!(an > 0.0)) continue;
    const double rhs = a.dot(ev.u_b) - ev.rate[ui] - cfg.alpha * ev.h_i[ui] + an * (p_.d_bar + cfg.row_margin_torque);
    A[static_cast<std::size_t>(m)] = -a;
    B[static_cast<std::size_t>(m)] = -rhs;
    ++m;
  }
  out.rows = m;
  if (m == 0) {
    out.tau_B = u0;
    return out;
  }
  const BoxRowsQpResult<double> qp = solveBoxRowsQp<double, kRows>(tau_nom_B, p_.box, A, B, m, tol::kSafetyProjection);
  if (!qp.feasible) {
    out.tau_B = ev.u_b;
    out.backup_used = true;
    out.active = true;
    return out;
  }
  out.tau_B = qp.u;
  out.active = qp.u != u0;
  return out;
}

}  // namespace keepout
