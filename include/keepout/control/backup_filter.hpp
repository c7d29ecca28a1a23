#pragma once
// The safety filter on moving cones (docs/safety.md, S10): a backup-set
// control barrier function (Gurriet, Singletary and Ames 2020; Chen,
// Jankovic, Santillo and Ames 2021). The backup law pi_H turns the
// boresight g to a harbour d_H, an inertial direction clear of every cone
// over the run, and holds it there; its terminal set S (a sublevel set of a
// Lyapunov function, invariant under pi_H with |d| <= d_bar) keeps g within
// Phi_T of d_H. The barrier is the worst angular margin along pi_H's own
// trajectory from the state, over a horizon T_B, and the terminal term:
//   h(x, t) = min( min_i min_{tau in [0, T_B]} m_i(phi_b(tau; x), t + tau),  h_T(phi_b(T_B; x)) ).
// h >= 0 means: switching to pi_H now keeps every cone clear for the run.
// Its gradient in omega (the backup's sensitivities, forward-mode duals in
// 3 directions) gives one row per cone and one for S, so the problem stays a
// box and a few rows (solveBoxRowsQp). No row met: the backup's torque.
// The cones are predicted over the horizon from their motion at one instant
// (axis, axis_rate, half-angle and its rates): the prediction's error bound
// is charged to every margin (S10, "The prediction").

#include <array>
#include <cmath>
#include <limits>

#include "keepout/constraints/cone.hpp"
#include "keepout/control/controller.hpp"
#include "keepout/control/safety_filter.hpp"
#include "keepout/limits.hpp"
#include "keepout/result.hpp"

namespace keepout {

struct BackupFilterConfig {
  std::array<Vec3, limits::kMaxHarbours> harbours_N{};  // unit harbour directions d_H, inertial [-]
  int n_harbours = 0;                                    // how many of harbours_N are set (1..kMaxHarbours)
  double k_p = 2e-3;                // pi_H's attitude gain [1/s^2]
  double k_d = 0.0894;              // pi_H's rate gain [1/s] (2 sqrt(k_p): critically damped near the harbour)
  double torque_fraction = 0.8;     // U_b = torque_fraction (U_bar - d_bar): pi_H's torque norm bound [-]
  double saturation_knee = 0.7;     // pi_H's saturation is the identity below knee U_b [-]
  double terminal_half_angle = 0.06;  // Phi_T: S keeps g within it of d_H [rad]
  double horizon = 240.0;           // T_B [s]
  double step = 4.0;                // RK4 step of the backup's trajectory [s]
  double alpha = 0.05;              // class-K rate: dh/dt >= -alpha h [1/s]
  double buffer_rad = 0.0;          // beta: angle kept from every cone edge [rad]
  double row_activation = 0.3;      // a cone (or S) gets a row when its h_i is below this [rad]
  double row_margin_torque = 5e-6;  // nu / |a_i|: the rows' allowance for the held torque [N*m]
  double motion_jerk_bound = 0.0;   // bound of |d^2 w_i/dt^2| + |d^3 theta_i/dt^3| of every cone [rad/s^3]
  double early_stop_fraction = 0.25;  // the trajectory stops where V <= this c_T (deep in S) [-]
  int harbour_recheck_steps = 8;    // one other harbour, in turn, is evaluated every this many steps (all when h < 0) [-]
  double momentum_bound = 0.0;      // with wheels (env.stored_momentum): a bound of the system's |H| over the run [N*m*s]
};

/// The constants of pi_H's terminal set S = {V <= c_T}, with
/// V = |omega|^2/2 + k_p (1 - cos phi) - eps omega . e (S10, "The terminal set").
struct BackupTerminalSet {
  double eps = 0.0;          // the cross term's weight [1/s]
  double c_T = 0.0;          // the level [rad^2/s^2]
  double invariance = 0.0;   // min over the boundary's directions of the decrease bound (> 0: invariant) [rad^2/s^3]
  double torque_peak = 0.0;  // the largest unsaturated torque pi_H asks for in S [N*m]
  double rate_peak = 0.0;    // the largest |omega| in S [rad/s]
};

/// The filter's answer for one control step.
struct BackupStep {
  Vec3 tau_B = Vec3::Zero();    // the torque to apply, inside the box [N*m]
  Vec3 tau_backup_B = Vec3::Zero();  // pi_H's torque at the state [N*m]
  double h = 0.0;               // the barrier of the harbour used [rad]
  double h_terminal = 0.0;      // its terminal term h_T [rad]
  std::array<double, kMaxCones> h_cone{};  // each cone's h_i [rad]
  int cone = -1;                // the cone of h (-1: the terminal term)
  int harbour = -1;             // the harbour used (0-based)
  int rows = 0;                 // rows of the problem [-]
  int samples = 0;              // RK4 steps of the backup's trajectories this step [-]
  bool viable = false;          // h >= 0: pi_H from here keeps every cone clear
  bool active = false;          // a row changed the law's torque
  bool backup_used = false;     // the backup's torque was applied (h < 0 or no torque met the rows)
};

/// One harbour's clearance from one cone over a span of time.
struct HarbourCheck {
  double clearance = -std::numeric_limits<double>::infinity();  // lower bound of the margin over the span [rad]
  double t_worst = 0.0;  // the sample of the smallest margin [s]
  bool complete = false; // the span was covered within limits::kMaxHarbourSamples
};

/// A lower bound of cone motion(t)'s angular margin at the harbour d_H over
/// [t0, t1]: keep-out angle(y, d_H) - theta, keep-in theta - angle(y, d_H).
/// The margin is Lipschitz in t with constant `lipschitz` >= max|y'| +
/// max|theta'| [rad/s] over the span, so samples dt apart with L dt / 2
/// subtracted bound it between them. motion_at(t) returns the zone's
/// ConeMotion (as stated). Domain: d_H unit, t1 >= t0, dt > 0, lipschitz >=
/// 0; more than limits::kMaxHarbourSamples samples: complete = false.
template <typename MotionAt>
HarbourCheck checkHarbour(const Vec3& d_H, ConstraintKind kind, MotionAt&& motion_at, double t0, double t1, double dt,
                          double lipschitz) {
  HarbourCheck out;
  const double n = std::ceil((t1 - t0) / dt);
  if (!(n >= 0.0) || n + 1.0 > static_cast<double>(limits::kMaxHarbourSamples)) return out;
  const int count = static_cast<int>(n) + 1;
  double worst = std::numeric_limits<double>::infinity();
  for (int k = 0; k < count; ++k) {  // count <= kMaxHarbourSamples
    const double t = std::min(t0 + k * dt, t1);
    const ConeMotion m = motion_at(t);
    const double a = angleBetween(Vec3(m.axis.normalized()), d_H);
    const double margin = kind == ConstraintKind::KeepIn ? m.half_angle - a : a - m.half_angle;
    if (margin < worst) {
      worst = margin;
      out.t_worst = t;
    }
  }
  out.clearance = worst - 0.5 * lipschitz * dt;
  out.complete = true;
  return out;
}

namespace detail {
/// The constants one backup filter forms once in make().
struct BackupParams {
  BackupFilterConfig cfg;
  BackupTerminalSet terminal;
  ConeSet cones_N;
  std::array<double, kMaxCones> motion_time{};  // the instant each cone's motion holds at [s]
  std::array<Mat3, kMaxCones> step_rot{};       // exp(step w_i^): a cone's axis one RK4 step on [-]
  Mat3 J_B = Mat3::Identity(), J_inv_B = Mat3::Identity();  // [kg*m^2], [1/(kg*m^2)]
  Vec3 box = Vec3::Zero();   // U_k [N*m]
  double d_bar = 0.0;        // [N*m]
  double U_b = 0.0;          // pi_H's torque bound [N*m]
  int steps = 0;             // RK4 steps over the horizon [-]
  bool stored = false;       // wheels: the gyroscopic torque is omega x R^T H_N
};
}  // namespace detail

class BackupFilter {
 public:
  /// The terminal set of pi_H for these gains, inertia and disturbance
  /// bound: eps chosen from limits::kBackupEpsCandidates, c_T =
  /// (k_p - eps^2)(1 - cos Phi_T), and the invariance bound checked on
  /// limits::kBackupTerminalGrid directions (S10). Domain: k_p, k_d > 0,
  /// 0 < Phi_T <= pi/2, lambda_min > 0, d_bar >= 0.
  /// With momentum_bound >= 0 (wheels) the gyroscopic torque in S is
  /// bounded by rate_peak momentum_bound, else by the body's own
  /// (lambda_max - lambda_min) |omega|^2 / 2.
  static BackupTerminalSet terminalSet(double k_p, double k_d, double terminal_half_angle, double lambda_min,
                                       double lambda_max, double d_bar, double momentum_bound = -1.0);

  /// Domain: 1..kMaxHarbours unit harbours, gains > 0, 0 < torque_fraction
  /// <= 1, 0 < saturation_knee < 1, 0 < Phi_T <= pi/2, horizon / step an
  /// integer count <= limits::kBackupMaxSteps, alpha > 0, every cone on
  /// sensor 0, inertia symmetric positive-definite, a finite box with
  /// guaranteedBrake() > 0; S invariant (terminalSet().invariance > 0) and
  /// unsaturated (torque_peak <= knee U_b). Outside it an Error saying what
  /// is allowed. The cones may move (their motion holds at t = 0 until
  /// setMotion).
  static Result<BackupFilter> make(const BackupFilterConfig& cfg, const ConeSet& cones_N, const Mat3& inertia_B,
                                   const BrakingEnvelope& env);

  /// Cone i's motion at time t [s] (the sky, each control period); the
  /// filter predicts it over the horizon from there. Domain as
  /// ConeSet::setMotion; t finite.
  Status setMotion(int i, const ConeMotion& m, double t);

  /// With wheels (env.stored_momentum at make()): the system's angular
  /// momentum H_N = R (J omega + G h) at the next apply() [N*m*s]; the
  /// backup's trajectory keeps it (S10, "With wheels"), and apply()'s
  /// torques are the wheels' reaction torques. Domain: finite.
  void setStoredMomentum(const Vec3& H_N) { H_N_ = H_N; }

  /// Forgets the harbour in use, the recheck count and turn.
  void reset() {
    harbour_ = 0;
    since_recheck_ = 0;
    next_other_ = 0;
  }

  /// The filtered torque for the law's tau_nom_B at state x and time t [s],
  /// held over the next control period. Never allocates. Domain: finite x
  /// (R_NB in SO(3)), finite tau_nom_B, t finite.
  BackupStep apply(const AttitudeState& x, const Vec3& tau_nom_B, double t);

  /// The barrier of harbour k alone at (x, t), with its rows' terms: what
  /// apply() forms (the tests' oracle). Domain: 0 <= k < n_harbours, x as apply's.
  struct Evaluation {
    double h = std::numeric_limits<double>::infinity();  // [rad]
    std::array<double, kMaxCones + 1> h_i{};      // the cones' h_i, then h_T [rad]
    std::array<Vec3, kMaxCones + 1> dh_domega{};  // their gradients in omega_BN_B [rad*s]
    std::array<double, kMaxCones + 1> rate{};     // their rates along pi_H at the state [rad/s]
    Vec3 u_b = Vec3::Zero();                      // pi_H's torque at x [N*m]
    int worst = -1;                               // the index of h in h_i
    int steps = 0;                                // RK4 steps taken [-]
  };
  Evaluation evaluate(int k, const AttitudeState& x, double t) const;

  const BackupTerminalSet& terminal() const { return p_.terminal; }
  double backupTorqueBound() const { return p_.U_b; }

 private:
  detail::BackupParams p_;
  Vec3 H_N_ = Vec3::Zero();  // the system's momentum, with wheels [N*m*s]
  int harbour_ = 0;        // the harbour in use
  int since_recheck_ = 0;  // steps since another harbour was evaluated
  int next_other_ = 0;     // whose turn it is among the others: the offset after the one in use, 0..n_harbours - 2
};

}  // namespace keepout
