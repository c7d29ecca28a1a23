// Benchmarks of the control path and the simulator (docs/performance.md).
#include <benchmark/benchmark.h>

#include "keepout/dynamics/sensors.hpp"
#include "keepout/estimation/mekf.hpp"

#include "keepout/io/loader.hpp"
#include <cmath>
#include <thread>

#include "keepout/campaign/montecarlo.hpp"
#include "keepout/control/box_rows_qp.hpp"
#include "keepout/simulation/checked.hpp"
#include "keepout/simulation/rk4.hpp"
#include "keepout/simulation/simulator.hpp"

using namespace keepout;

namespace {

Scenario load(const char* file, const std::vector<Override>& o = {}) {
  return loadScenario(std::string(KEEPOUT_SOURCE_DIR) + "/scenarios/" + file, o);
}

// A mid-manoeuvre state of Example 2: the initial attitude advanced 0.3 rad
// about a fixed axis, so e_r, S and every barrier term are non-trivial.
AttitudeState midState(const Scenario& sc) {
  AttitudeState x = sc.initial;
  x.R_NB = x.R_NB * so3::exp(Vec3(0.1, -0.2, 0.2));
  x.omega_BN_B = Vec3(0.02, -0.01, 0.015);
  return x;
}

void BM_ControlUpdate_Example2(benchmark::State& st) {
  const Scenario sc = load("example2.toml");
  FtsmcController ctrl(sc.controller.ftsmc, sc.cones);
  const AttitudeState x = midState(sc);
  const AttitudeReference ref = sc.referenceAt(0.0);
  double t = 0.0;
  for (auto _ : st) {
    ControlOutput u = ctrl.update(x, ref, t);
    benchmark::DoNotOptimize(u);
    t += 1e-9;
  }
}
BENCHMARK(BM_ControlUpdate_Example2);

// The update's latency, as in a control loop: each update's state waits on
// the last one's torque, so successive updates cannot overlap. The state's
// R_NB(0, 0) and omega_x become themselves plus 1e-300 tau_x, which leaves
// their values as they are (1e-300 tau_x is far below half an ulp of either)
// but cannot be known before tau_x is. Against BM_ControlUpdate_Example2,
// whose updates are independent, it tells how much of an update is one chain
// of dependent operations (docs/performance.md, "fourth pass").
void BM_ControlUpdate_Example2_Chained(benchmark::State& st) {
  const Scenario sc = load("example2.toml");
  FtsmcController ctrl(sc.controller.ftsmc, sc.cones);
  AttitudeState x = midState(sc);
  const double R00 = x.R_NB(0, 0), omega_x = x.omega_BN_B.x();
  const AttitudeReference ref = sc.referenceAt(0.0);
  double t = 0.0;
  for (auto _ : st) {
    const ControlOutput u = ctrl.update(x, ref, t);
    x.R_NB(0, 0) = R00 + 1e-300 * u.tau_B.x();
    x.omega_BN_B.x() = omega_x + 1e-300 * u.tau_B.x();
    t += 1e-9;
  }
  if (x.R_NB(0, 0) != R00 || x.omega_BN_B.x() != omega_x) st.SkipWithError("the chained state moved");
}
BENCHMARK(BM_ControlUpdate_Example2_Chained);

// The same update in float (docs/precision.md): FtsmcLaw<float> at the
// state and reference rounded once, outside the loop, as a float flight
// build receives them.
void BM_ControlUpdate_Example2_Float(benchmark::State& st) {
  const Scenario sc = load("example2.toml");
  FtsmcLaw<float> law(sc.controller.ftsmc.cast<float>(), sc.cones.cast<float>());
  const AttitudeStateT<float> x = midState(sc).cast<float>();
  const AttitudeReferenceT<float> ref = sc.referenceAt(0.0).cast<float>();
  float t = 0.0f;
  for (auto _ : st) {
    ControlOutputT<float> u = law.update(x, ref, t);
    benchmark::DoNotOptimize(u);
    t += 1e-3f;
  }
}
BENCHMARK(BM_ControlUpdate_Example2_Float);

// The law's chain of calls that each wait on the last, as the formulas
// write it, with nothing else: the cones' margins -> the barrier's
// logarithm -> |e_r|^2 -> ln |e_r|^2 -> |e_r|^(p-1) -> S -> |S|^2 ->
// ln |S|^2 -> |S|^(q1-1) -> the torque, three logarithms and two
// exponentials (docs/performance.md, "Where the time goes now"). Measured
// in the update, the barrier's logarithm is mostly hidden beside the cones'
// other terms (fourth pass, "The update's floor, measured"); the definition
// stays so that the passes' figures compare.
void BM_LawCriticalPath(benchmark::State& st) {
  double x = 0.3;
  for (auto _ : st) {
    benchmark::DoNotOptimize(x);
    const double psi_y = std::log(x + 0.5) * 0.05;
    const double r2 = psi_y * psi_y + x;
    const double S = x + 0.05 * std::exp(-0.2 * std::log(r2));
    const double n2 = S * S + x;
    x = 0.3 + 1e-3 * std::exp(0.2 * std::log(n2));
  }
}
BENCHMARK(BM_LawCriticalPath);

// The goals' case of the safety filter (docs/safety.md): Example 2 at 1 N m
// with the small disturbance (bound 0.1), where S9's rows are in play; with
// the paper's bound 0.9 the factor of S9 is 1 and only S3's row is.
std::vector<Override> filteredExample2(const char* law = "\"ftsmc\"") {
  return {{"actuator.max_torque", "[1, 1, 1]"},
          {"safety.filter", "\"cbf\""},
          {"controller.law", law},
          {"disturbance.model", "\"sinusoid\""},
          {"disturbance.amplitude", "[0.05, 0.05, 0.05]"},
          {"disturbance.frequency", "[0.6283185307179586, 0.3141592653589793, 0.15707963267948966]"},
          {"disturbance.phase", "[0, 1.5707963267948966, 0]"},
          {"disturbance.bound", "0.1"}};
}

// The safety filter on Example 2's three cones: arg 0 is the mid-manoeuvre
// state at a fifth of its rate, where nothing binds (the common step);
// args 1 to 3 the same attitude closing straight on the nearest cone
// (H' = 0.227 rad at rest): 1 at 0.036 rad/s, just past the barrier
// (H' = -0.026 rad), where no torque keeps the rows (best braking); 2 at
// 0.033 rad/s (H' = 0.015 rad), where a row binds and the box-and-rows
// problem is solved; 3 at 0.12 rad/s (H' = -2.58 rad), far past it, where
// every cone keeps its rows.
void BM_SafetyFilter_Example2(benchmark::State& st) {
  const Scenario sc = load("example2.toml", filteredExample2());
  const SafetyFilter f =
      checked(SafetyFilter::make(sc.safety, sc.cones, sc.inertia_B, brakingEnvelope(sc), sc.sim.control_period));
  AttitudeState x = midState(sc);
  if (st.range(0) == 0) x.omega_BN_B *= 0.2;  // slow: far from every braking limit
  if (st.range(0) >= 1) {
    int i = -1;
    f.barrier(x, &i);
    const ConeApproach a = coneApproach(sc.cones, i, 0.0, x);
    constexpr double kSpeed[] = {0.0, 0.036, 0.033, 0.12};  // [rad/s]
    x.omega_BN_B = kSpeed[st.range(0)] * a.n_B;
  }
  const Vec3 tau(0.4, -0.3, 0.2);
  const SafetyStep probe = f.apply(x, tau);
  st.counters["active"] = probe.active ? 1.0 : 0.0;
  st.counters["infeasible"] = probe.infeasible ? 1.0 : 0.0;
  for (auto _ : st) {
    SafetyStep s = f.apply(x, tau);
    benchmark::DoNotOptimize(s);
  }
}
BENCHMARK(BM_SafetyFilter_Example2)->DenseRange(0, 3);

// The filter's cost per step of a whole filtered run (docs/safety.md,
// "Cost"): the same case from Example 2's start, 200 s at 100 Hz; each
// iteration replays one of the run's 20 001 control steps, in order (the
// law's torque at the recorded state). Arg 0: ftsmc; 1: geometric-pd,
// which leans on the filter the most. Counters: the replayed steps' share
// where a row bound (active) and where none could be met (infeasible).
void BM_SafetyFilter_Example2_Run(benchmark::State& st) {
  const Scenario sc = load("example2.toml", filteredExample2(st.range(0) == 0 ? "\"ftsmc\"" : "\"geometric-pd\""));
  const SafetyFilter f =
      checked(SafetyFilter::make(sc.safety, sc.cones, sc.inertia_B, brakingEnvelope(sc), sc.sim.control_period));
  const std::vector<TrajectorySample> run = simulate(sc).samples;
  std::vector<AttitudeState> x(run.size());
  for (std::size_t k = 0; k < run.size(); ++k) x[k] = {so3::fromQuaternion(run[k].q_NB), run[k].omega_B};
  double active = 0.0, infeasible = 0.0;
  for (std::size_t k = 0; k < run.size(); ++k) {
    const SafetyStep s = f.apply(x[k], run[k].tau_nom);
    active += s.active;
    infeasible += s.infeasible;
  }
  st.counters["active"] = active / static_cast<double>(run.size());
  st.counters["infeasible"] = infeasible / static_cast<double>(run.size());
  std::size_t k = 0;
  for (auto _ : st) {
    SafetyStep s = f.apply(x[k], run[k].tau_nom);
    benchmark::DoNotOptimize(s);
    if (++k == run.size()) k = 0;
  }
}
BENCHMARK(BM_SafetyFilter_Example2_Run)->Arg(0)->Arg(1);

// The filter's problem (docs/safety.md, S6 and S9): the projection of the
// law's torque onto the 1 N m box and three cone rows. Arg k: the law's
// torque violates k of the rows (0: the box clip only).
void BM_BoxRowsQp_ThreeRows(benchmark::State& st) {
  const Vec3 U = Vec3::Ones();
  std::array<Vec3, 3> a{Vec3(1.0, 0.2, 0.0), Vec3(0.1, 1.0, 0.3), Vec3(-0.2, 0.1, 1.0)};
  std::array<double, 3> b{0.5, 0.5, 0.5};
  Vec3 u0(1.2, -0.3, 0.2);  // the box clips x only
  if (st.range(0) >= 1) u0 = Vec3(0.9, -0.3, 0.2);
  if (st.range(0) >= 2) u0 = Vec3(0.9, 0.8, 0.2);
  if (st.range(0) >= 3) u0 = Vec3(0.9, 0.8, 0.9);
  const BoxRowsQpResult<double> probe = solveBoxRowsQp<double, 3>(u0, U, a, b, 3, 1e-12);
  st.counters["iterations"] = probe.iterations;
  for (auto _ : st) {
    BoxRowsQpResult<double> r = solveBoxRowsQp<double, 3>(u0, U, a, b, 3, 1e-12);
    benchmark::DoNotOptimize(r);
  }
}
BENCHMARK(BM_BoxRowsQp_ThreeRows)->Arg(0)->Arg(1)->Arg(2)->Arg(3);

// The wheel allocation of example1_wheels (docs/actuators.md): arg 0 a
// torque within the limits (the minimum-norm solution), arg 1 one five
// times the wheels' torque (the exact scale search over the null space).
void BM_WheelAllocation_Pyramid4(benchmark::State& st) {
  const Scenario sc = load("example1_wheels.toml");
  const WheelArray& w = *sc.wheels;
  const Vec3 omega(0.01, -0.02, 0.015);
  WheelVec Omega(4);
  Omega << 300.0, -150.0, 50.0, 500.0;  // [rad/s]
  const WheelVec h = w.momentum(Omega, omega);
  const WheelVec f = w.friction(Omega, sc.sim.control_period);
  const Vec3 tau = (st.range(0) == 0 ? 0.05 : 1.0) * Vec3(0.6, -0.5, 0.62);
  const WheelCommand probe = allocateWheels(w, tau, omega, h, Omega, f, sc.sim.control_period);
  st.counters["scale"] = probe.scale;
  for (auto _ : st) {
    WheelCommand c = allocateWheels(w, tau, omega, h, Omega, f, sc.sim.control_period);
    benchmark::DoNotOptimize(c);
  }
}
BENCHMARK(BM_WheelAllocation_Pyramid4)->Arg(0)->Arg(1);

void BM_Potential_Example2(benchmark::State& st) {
  const Scenario sc = load("example2.toml");
  const ConeSet cones_D = sc.cones.inFrame(sc.R_ND0);
  const Mat3 R_DB = sc.R_ND0.transpose() * midState(sc).R_NB;
  for (auto _ : st) {
    PotentialEval p = evaluatePotential(R_DB, cones_D, sc.controller.ftsmc.alpha, true, true);
    benchmark::DoNotOptimize(p);
  }
}
BENCHMARK(BM_Potential_Example2);

// One RK4 step of Example 1 at 100 Hz under a constant torque. The state
// restarts every 1000 steps (10 s), so that the rates stay those of a
// manoeuvre (0.1 to 2 rad/s) rather than spinning up without bound.
// step(body, x, tau, dist, t, h) takes the step.
template <class Step>
void rk4StepLoop(benchmark::State& st, const Step& step) {
  const Scenario sc = load("example1.toml");
  const RigidBody body = RigidBody::fromInertia(sc.inertia_B);
  const RigidState x0{sc.initial.R_NB, sc.initial.omega_BN_B};
  RigidState x = x0;
  const Vec3 tau(0.1, -0.2, 0.05);
  double t = 0.0;
  long k = 0;
  for (auto _ : st) {
    x = step(body, x, tau, sc.disturbance, t, 0.01);
    t += 0.01;
    if (++k % 1000 == 0) x = x0;
    benchmark::DoNotOptimize(x);
  }
}

void BM_Rk4Step(benchmark::State& st) {
  rk4StepLoop(st, [](const RigidBody& body, const RigidState& x, const Vec3& tau, const Disturbance& d, double t,
                     double h) { return rk4Step(body, x, tau, d, t, h); });
}
BENCHMARK(BM_Rk4Step);

// The same step as simulate() takes it: the disturbance's stage torques
// from a DisturbanceSampler (one sincos per step instead of twelve sin/cos).
void BM_Rk4Step_Sampled(benchmark::State& st) {
  const DisturbanceSampler stages(load("example1.toml").disturbance, 0.01);
  rk4StepLoop(st, [&](const RigidBody& body, const RigidState& x, const Vec3& tau, const Disturbance& d, double t,
                      double h) { return rk4Step(body, x, tau, d, stages.at(t), t, h); });
}
BENCHMARK(BM_Rk4Step_Sampled);

// The whole of Example 1 at 1 kHz control (200 000 steps), metrics only in
// memory except one row per second. items_per_second = control steps/s.
void BM_Example1Run_1kHz(benchmark::State& st) {
  const Scenario sc = load("example1.toml", {{"simulation.control_period", "0.001"},
                                              {"simulation.output_every", "1000"}});
  long steps = 0;
  for (auto _ : st) {
    SimulationResult r = simulate(sc);
    steps += r.summary.steps;
    benchmark::DoNotOptimize(r);
  }
  st.SetItemsProcessed(steps);
}
BENCHMARK(BM_Example1Run_1kHz)->Unit(benchmark::kMillisecond);

// Whole runs of sc as the Monte Carlo campaign runs them: no trajectory kept.
void timeCampaignRuns(benchmark::State& st, const Scenario& sc) {
  SimulationOptions opt;
  opt.keep_trajectory = false;
  long steps = 0;
  for (auto _ : st) {
    SimulationResult r = simulate(sc, opt);
    steps += r.summary.steps;
    benchmark::DoNotOptimize(r);
  }
  st.SetItemsProcessed(steps);
}

// Example 1 at 100 Hz.
void BM_Example1Run_100Hz_NoTrajectory(benchmark::State& st) { timeCampaignRuns(st, load("example1.toml")); }
BENCHMARK(BM_Example1Run_100Hz_NoTrajectory)->Unit(benchmark::kMillisecond);

// The LEO star tracker (leo_star_tracker.toml: 1200 s at 10 Hz, the Sun, the
// Moon and the Earth as cones, the gravity gradient from the orbit) on the
// ideal actuator, as the law campaigns of docs/sky.md run it.
void BM_LeoStarTrackerRun_10Hz_NoTrajectory(benchmark::State& st) {
  timeCampaignRuns(st, load("leo_star_tracker.toml", {{"actuator", "{type = \"ideal\"}"}}));
}
BENCHMARK(BM_LeoStarTrackerRun_10Hz_NoTrajectory)->Unit(benchmark::kMillisecond);

// The same on the four-wheel pyramid (example1_wheels, 400 s at 100 Hz with
// the law; the run stops where it enters the cone, so it is set without the
// cone to time whole runs).
void BM_Example1WheelsRun_100Hz_NoTrajectory(benchmark::State& st) {
  timeCampaignRuns(st, load("example1_wheels.toml", {{"keep_out", "[]"}}));
}
BENCHMARK(BM_Example1WheelsRun_100Hz_NoTrajectory)->Unit(benchmark::kMillisecond);

// The imported survey scan (profile_scan.toml, 601 rows): one evaluation of
// the interpolant at a time spread over the profile (a binary search over
// the rows, one exp, J_r and its rate), and a whole run.
void BM_ReferenceTable_At(benchmark::State& st) {
  const Scenario sc = load("profile_scan.toml");
  double t = 0.0;
  for (auto _ : st) {
    benchmark::DoNotOptimize(sc.reference.at(t));
    t = t < 299.0 ? t + 0.7071 : 0.0;
  }
}
BENCHMARK(BM_ReferenceTable_At);
void BM_ProfileScanRun_100Hz_NoTrajectory(benchmark::State& st) { timeCampaignRuns(st, load("profile_scan.toml")); }
BENCHMARK(BM_ProfileScanRun_100Hz_NoTrajectory)->Unit(benchmark::kMillisecond);

}  // namespace

namespace {

// The Monte Carlo target of docs/performance.md: 1000 dispersed runs of
// Example 1 (200 s at 100 Hz, no trajectories) on every core.
void BM_MonteCarlo_Example1_1000Runs(benchmark::State& st) {
  const Scenario sc = load("example1.toml");
  const int threads = static_cast<int>(std::max(1U, std::thread::hardware_concurrency()));
  for (auto _ : st) {
    std::vector<McRow> rows = runMonteCarlo(sc, sc.montecarlo, 1, 0, 1000, threads);
    benchmark::DoNotOptimize(rows);
  }
  st.counters["threads"] = threads;
  st.SetItemsProcessed(st.iterations() * 1000 * sc.sim.steps());
}
BENCHMARK(BM_MonteCarlo_Example1_1000Runs)->Iterations(1)->Unit(benchmark::kSecond)->UseRealTime();

// What the flight computer sees (docs/sensing.md): Example 1 reading the
// MEKF from the goal sensors with one period of delay, and the MEKF's own
// steps (a 100 Hz gyro propagation; a tracker update).
void BM_Example1Run_100Hz_Mekf(benchmark::State& st) {
  timeCampaignRuns(st, load("example1.toml", {{"estimator.type", "\"mekf\""}, {"timing.delay_steps", "1"}}));
}
BENCHMARK(BM_Example1Run_100Hz_Mekf)->Unit(benchmark::kMillisecond);
void BM_Mekf_Propagate(benchmark::State& st) {
  Mekf f(Mat3::Identity(), Vec3::Zero(), 1e-8 * Mat6::Identity(), gyroNoiseFromSpec(0.01, 0.001));
  const Vec3 omega(0.01, -0.02, 0.005);
  for (auto _ : st) {
    f.propagate(omega, 0.01);
    benchmark::DoNotOptimize(f.covariance());
  }
}
BENCHMARK(BM_Mekf_Propagate);
void BM_Mekf_Update(benchmark::State& st) {
  const Mekf f0(Mat3::Identity(), Vec3::Zero(), 1e-8 * Mat6::Identity(), gyroNoiseFromSpec(0.01, 0.001));
  const Mat3 R_meas = so3::exp(Vec3(1e-5, -2e-5, 3e-5));
  const Mat3 R_nu = 5.9e-10 * Mat3::Identity();
  for (auto _ : st) {
    Mekf f = f0;  // the same update every time, not a filter converging over the loop
    f.update(R_meas, R_nu);
    benchmark::DoNotOptimize(f.attitude());
  }
}
BENCHMARK(BM_Mekf_Update);

}  // namespace
