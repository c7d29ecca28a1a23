#pragma once
// The closed-loop simulator: sampled control (zero-order hold), RK4 substeps,
// the actuator, and the run metrics of summary.json. The run's geometry and
// settings stay in the Problem; writers take both. simulate() is a loop over
// components (docs/architecture.md, "The simulator's components").

#include <array>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "keepout/control/bounds.hpp"
#include "keepout/simulation/actuator.hpp"
#include "keepout/simulation/problem.hpp"

namespace keepout {

/// One output row (trajectory.csv). Control-dependent fields are those of
/// the control evaluated at t and held over [t, t + control_period).
struct TrajectorySample {
  double t = 0.0;                  // [s]
  Quat q_NB;                       // attitude, body -> inertial, w >= 0
  Vec3 omega_B = Vec3::Zero();     // [rad/s]
  double tr_Re = 3.0;              // [-]
  double err_angle_deg = 0.0;      // rotation angle of R_e [deg]
  double psi = 0.0;                // Psi of the law that ran [-]
  double psi_x = 0.0;              // [-]
  Vec3 e_w = Vec3::Zero();         // [rad/s]
  Vec3 tau_nom = Vec3::Zero();     // the law's torque, before the safety filter [N*m]
  Vec3 tau_cmd = Vec3::Zero();     // commanded (the filter's output; = tau_nom without it) [N*m]
  Vec3 tau = Vec3::Zero();         // applied (after saturation) [N*m]
  Vec3 tau_d = Vec3::Zero();       // disturbance at t [N*m]
  Vec3 S = Vec3::Zero();           // sliding variable [rad/s]
  Vec3 delta_hat = Vec3::Zero();   // the law's internal state at t (kulumani-lee's estimate) [N*m]
  Vec3 b_N = Vec3::Zero();         // sensor 0's boresight, inertial frame [-]
  std::array<Vec3, kMaxSensors> sensor_b_N{};  // each sensor's boresight, inertial frame [-]
  std::array<double, kMaxCones> margin_deg{};  // per-cone angular margin [deg]
  double min_margin_deg = 0.0;     // smallest over the cones [deg] (meaningless without cones)
  DomainStatus status = DomainStatus::Ok;  // the control's status; psi, psi_x, S are undefined unless Ok
  bool filter_active = false;      // the safety filter changed the torque (docs/safety.md)
  double h_min = 0.0;              // braking barrier min_i H_i (S3) [rad]; only with the filter
  // Reaction wheels (docs/actuators.md); unset without them.
  std::array<double, kMaxWheels> wheel_speed{};   // Omega_i, relative to the body [rad/s]
  std::array<double, kMaxWheels> wheel_torque{};  // a_i = u_i + f_i held from t: motor after limits, plus friction [N*m]
  Vec3 H_N = Vec3::Zero();         // system angular momentum R (J omega + G h), inertial frame [N*m*s]
  // The estimator (docs/sensing.md); unset with [estimator] type = "truth".
  double est_err_deg = 0.0;        // angle between the estimated and the true attitude [deg]
  Vec3 bias_est_B = Vec3::Zero();  // the estimated gyro bias b_hat [rad/s]
  double est_3sigma_deg = 0.0;     // 3 sigma of the attitude error, the largest axis of P's attitude block [deg]
  bool tracker_valid = false;      // a tracker measurement arrived at this step
  double est_nees = 0.0;           // the attitude error's NEES against P (chi-square, 3 dof, when consistent) [-]
};

struct RunSummary {
  std::string scenario;                 // the problem's name
  LawKind law = LawKind::Ftsmc;
  long steps = 0;                       // control steps executed
  double wall_time_s = 0.0;             // [s] (the only non-deterministic field)
  DomainStatus status = DomainStatus::Ok;  // Ok, or why the run stopped: the law's domain status there
  std::optional<double> terminated_t_s; // time the run stopped early [s]
  int n_cones = 0;
  std::optional<double> min_margin_deg; // over every RK4 step [deg]; none without cones
  std::optional<double> min_margin_t_s; // [s]
  int min_margin_cone = -1;             // 0-based
  std::array<double, kMaxCones> cone_min_margin_deg{};  // each constraint's smallest margin [deg] (n_cones used)
  std::array<double, kMaxCones> cone_min_margin_t_s{};  // ... and its time [s]
  bool violated = false;                // some margin <= 0 at some RK4 step
  bool assumption3_holds = true;
  std::optional<double> settle_time_s;  // first t after which err angle <= settle_tol_deg [s]
  double final_err_angle_deg = 0.0;     // [deg]
  double final_ew_norm = 0.0;           // [rad/s]
  double final_psi = 0.0;               // [-]
  double peak_torque_Nm = 0.0;          // max over t and axes of |tau_k| applied (per-axis peak) [N*m]
  double peak_torque_norm_Nm = 0.0;     // max over t of ||tau applied|| [N*m]
  double effort_Nms = 0.0;              // integral of ||tau applied|| dt [N*m*s]
  double chattering_Nm_per_s = 0.0;     // total variation of tau applied / simulated time [N*m/s]
  Vec3 final_delta_hat = Vec3::Zero();  // the law's internal state at the end (zero without) [N*m]
  long saturated_steps = 0;             // control steps where a limit clipped
  bool viable_start = true;             // H(x(0)) >= 0: the start can be saved by braking (docs/safety.md, S3)
  bool filter = false;                  // [safety] filter = "cbf" ran
  long filter_active_steps = 0;         // control steps where the filter changed the torque
  long filter_infeasible_steps = 0;     // ... where no torque kept the barrier row (best braking applied)
  std::optional<double> min_barrier;    // min over control steps of min_i H_i [rad]; only with the filter
  int n_wheels = 0;                     // [actuator] type = "wheels": the wheel count; 0 otherwise
  std::optional<double> max_wheel_speed_rpm;  // max |Omega_i| over every RK4 step [rpm]; only with wheels
  long wheel_torque_saturated_steps = 0;      // control steps where a torque or power limit bound a wheel
  long wheel_speed_saturated_steps = 0;       // ... where the speed limit cut a wheel's torque
  std::optional<double> momentum_drift_Nms;   // max over every RK4 step of ||H_N(t) - H_N(0)|| [N*m*s]; only with wheels
  EstimatorKind estimator = EstimatorKind::Truth;  // what the law read (docs/sensing.md)
  std::optional<double> est_err_rms_deg;  // RMS over the control instants of the estimate's attitude error [deg]; only with an estimator
  std::optional<double> est_err_max_deg;  // ... its largest [deg]
  std::optional<double> tracker_blind_s;  // tracker epochs without a measurement (the Sun) times its period [s]
  std::optional<double> max_estimation_margin_deg;  // the largest estimation margin the filter kept (E9) [deg]; with the filter
  std::optional<double> reach_time_s;   // first t with ||S|| <= kReachTol [s]; none for geometric-pd
  double lambda = 0.0;                  // [1/s]
  double lambda_smallest = 0.0;         // [1/s]
  bool lambda_auto = true;
  PaperBounds bounds;
  std::vector<std::string> warnings;
};

/// ||S|| at or below this [rad/s] counts as reached in reach_time_s.
inline constexpr double kReachTol = 1e-3;

struct SimulationOptions {
  bool keep_trajectory = true;                     // false: metrics only (Monte Carlo)
  std::function<void(double fraction)> progress;   // called ~100 times if set
  /// Builds the run's actuator in place of makeActuator(problem) when set:
  /// a caller's own actuator model (tests/test_actuator.cpp has one).
  ActuatorFactory make_actuator;
};

struct SimulationResult {
  std::vector<TrajectorySample> samples;  // every output_every-th control step and the final state
  RunSummary summary;
};

/// Runs a validated problem. Deterministic: the same problem gives
/// bit-identical samples and summary (except wall_time_s).
SimulationResult simulate(const Problem& sc, const SimulationOptions& opt = {});

}  // namespace keepout
