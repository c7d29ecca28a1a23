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

#include "keepout/control/backup_filter.hpp"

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
