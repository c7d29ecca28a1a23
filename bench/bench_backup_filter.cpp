// The backup filter on moving cones (docs/safety.md, S10; docs/performance.md):
// apply() for three moving cones, the prototype's LEO case (the Earth's limb
// turning at the orbit rate, the Sun, the Moon; harbours +-n), at a viable
// state mid-slew, 37 deg from the harbour -n (counter rk4_steps: the backup's
// RK4 steps per apply, at most 60 per harbour before the early stop).
// Arg 0: the other harbour every 8 steps (the filter's default: the mean
// cost of a step); 1: every step (the worst step); 2: evaluate() of one
// harbour alone. Compare BM_SafetyFilter_Example2 (fixed cones).

#include <benchmark/benchmark.h>

#include <Eigen/Geometry>
#include <cmath>
#include <numbers>
#include <string>
#include <vector>

#include "keepout/control/backup_filter.hpp"
#include "keepout/io/loader.hpp"
#include "keepout/simulation/backup.hpp"
#include "keepout/simulation/environment.hpp"
#include "keepout/simulation/simulator.hpp"

namespace {

using namespace keepout;

BackupFilter leoFilter(int recheck) {
  constexpr double kDeg = std::numbers::pi / 180.0;
  const double mu = 398600.4418, R_E = 6378.137, a = R_E + 500.0;
  ConeSet cones = *ConeSet::withBoresight(Vec3::UnitZ());
  Cone earth = *Cone::fromAxisAngle(-Vec3::UnitX(), std::asin(R_E / a) + 15.0 * kDeg);
  earth.axis_rate = Vec3(0.0, 0.0, std::sqrt(mu / (a * a * a)));
  (void)cones.add(earth);
  Cone sun = *Cone::fromAxisAngle(Vec3(std::cos(25 * kDeg), 0.0, std::sin(25 * kDeg)), 45.0 * kDeg);
  sun.axis_rate = Vec3(0.0, 1.99e-7, 0.0);  // about a degree a day
  (void)cones.add(sun);
  Cone moon = *Cone::fromAxisAngle(Vec3(0.2, 0.95, 0.24).normalized(), 20.0 * kDeg);
  moon.axis_rate = Vec3(0.0, 0.0, 2.7e-6);
  (void)cones.add(moon);
  BackupFilterConfig cfg;
  cfg.harbours_N = {Vec3::UnitZ(), -Vec3::UnitZ(), Vec3::Zero(), Vec3::Zero()};
  cfg.n_harbours = 2;
  cfg.harbour_recheck_steps = recheck;
  const Mat3 J = Vec3(8.0, 10.0, 12.0).asDiagonal();
  return *BackupFilter::make(cfg, cones, J, BrakingEnvelope{Vec3::Constant(0.01), 2e-4, false});
}

void BM_BackupFilter_ThreeMovingCones(benchmark::State& st) {
  BackupFilter f = leoFilter(st.range(0) == 1 ? 1 : 8);
  AttitudeState x;  // the boresight at (0, 0.6, -0.8), 37 deg from -n, turning
  x.R_NB = Eigen::Quaterniond::FromTwoVectors(Vec3::UnitZ(), Vec3(0.0, 0.6, -0.8)).toRotationMatrix();
  x.omega_BN_B = Vec3(0.002, -0.001, 0.001);
  const Vec3 tau(0.004, -0.003, 0.002);
  const double t = 0.0;
  const BackupStep probe = f.apply(x, tau, t);
  st.counters["h_deg"] = probe.h * 180.0 / std::numbers::pi;
  st.counters["rows"] = probe.rows;
  st.counters["viable"] = probe.viable;
  if (st.range(0) == 2) {
    st.counters["rk4_steps"] = f.evaluate(0, x, t).steps;
    for (auto _ : st) {
      BackupFilter::Evaluation ev = f.evaluate(0, x, t);
      benchmark::DoNotOptimize(ev);
    }
    return;
  }
  long samples = 0, steps = 0;
  for (auto _ : st) {
    BackupStep s = f.apply(x, tau, t);
    samples += s.samples;
    ++steps;
    benchmark::DoNotOptimize(s);
  }
  st.counters["rk4_steps"] = steps ? static_cast<double>(samples) / static_cast<double>(steps) : 0.0;
}
BENCHMARK(BM_BackupFilter_ThreeMovingCones)->DenseRange(0, 2)->Unit(benchmark::kMicrosecond);

}  // namespace

namespace {

using namespace keepout;

// One filtered control step of scenarios/leo_star_tracker.toml with
// [safety] filter = "cbf" (docs/safety.md, S10, "The filter in the
// simulator"): the backup filter on its three moving cones (the Sun, the
// Moon, the Earth), its harbours from the search at load, replaying the
// states, the law's torques and the system's momentum of the filtered run,
// 10 Hz over 1200 s, one control step per iteration, as the simulator's
// FilterStage calls it: each cone's motion where the sky is at t_k
// (setMotion), the momentum, apply(). The Environment's own step is
// BM_SkyEnvironmentStep_ThreeBodies. Arg 0: the filter's default, another
// harbour every 8 steps (the mean step); 1: another harbour every step (the
// worst step while h >= 0: two barriers). Counter rk4_steps: the backup's
// RK4 steps per apply.
void BM_BackupFilter_LeoStarTrackerStep(benchmark::State& st) {
  Problem p =
      loadScenario(std::string(KEEPOUT_SOURCE_DIR) + "/scenarios/leo_star_tracker.toml", {{"safety.filter", "\"cbf\""}});
  const SimulationResult run = simulate(p);
  if (st.range(0) == 1) p.backup->harbour_recheck_steps = 1;
  // The Environment at each sample's t, once: its cost is not the filter's.
  Environment env(p);
  struct Step {
    AttitudeState x;
    Vec3 tau_nom_B, H_N;
    double t;
    std::array<ConeMotion, kMaxCones> motion;
  };
  std::vector<Step> steps;
  for (const TrajectorySample& s : run.samples) {
    env.step(s.t);
    Step k{{s.q_NB.toRotationMatrix(), s.omega_B}, s.tau_nom, s.H_N, s.t, {}};
    for (int i = 0; i < p.cones.size(); ++i) k.motion[static_cast<std::size_t>(i)] = coneMotionOf(env.cones()[i]);
    steps.push_back(k);
  }
  BackupFilter f = makeBackupFilter(p).value();
  std::size_t k = 0;
  long samples = 0, count = 0, active = 0;
  for (auto _ : st) {
    const Step& s = steps[k];
    for (int i = 0; i < p.cones.size(); ++i) (void)f.setMotion(i, s.motion[static_cast<std::size_t>(i)], s.t);
    f.setStoredMomentum(s.H_N);
    const BackupStep out = f.apply(s.x, s.tau_nom_B, s.t);
    benchmark::DoNotOptimize(out);
    samples += out.samples;
    active += out.active;
    ++count;
    if (++k == steps.size()) {
      k = 0;
      f.reset();
    }
  }
  st.counters["rk4_steps"] = count ? static_cast<double>(samples) / static_cast<double>(count) : 0.0;
  st.counters["active_share"] = count ? static_cast<double>(active) / static_cast<double>(count) : 0.0;
  st.counters["harbours"] = p.backup->n_harbours;
  st.counters["run_steps"] = static_cast<double>(steps.size());
}
BENCHMARK(BM_BackupFilter_LeoStarTrackerStep)->Arg(0)->Arg(1)->Unit(benchmark::kMicrosecond);

}  // namespace
