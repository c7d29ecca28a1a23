// Benchmarks of the sky layer (docs/sky.md, "Cost"; docs/performance.md).
// The budget: the sky adds at most 40 ns per control step for three
// bodies. BM_SkyStep_100Hz is that step: SkyModel::update at t advancing by
// 10 ms, its knot refits amortised over the run (an ephemeris knot every
// 600 s of t, a sky knot every 30 s). BM_SkyControlStep_ThreeBodies is all
// the sky adds to one control step of the simulator, the cones included.
#include <benchmark/benchmark.h>

#include "keepout/control/law.hpp"
#include "keepout/io/loader.hpp"
#include "keepout/simulation/environment.hpp"
#include "keepout/sky/ephemeris.hpp"
#include "keepout/sky/sky_model.hpp"

using namespace keepout;

namespace {

sky::SkyModel leoSky() {
  const sky::Epoch epoch = sky::Epoch::parse("2027-06-01T00:00:00Z").value();
  return sky::SkyModel::create(epoch, sky::Orbit::circular(sky::OrbitModel::J2, 500.0, 97.4, 30.0, 0.0).value())
      .value();
}

// The per-step call at 100 Hz: three bodies, the limb, r, v, a.
void BM_SkyStep_100Hz(benchmark::State& st) {
  sky::SkyModel model = leoSky();
  double t = 0.0;
  for (auto _ : st) {
    benchmark::DoNotOptimize(model.update(t));
    benchmark::DoNotOptimize(model.state());
    t += 0.01;
  }
  st.counters["t_end_s"] = t;
}
BENCHMARK(BM_SkyStep_100Hz);

// The same on an eccentric orbit (the Earth's rates all non-zero; the work is
// the same, so this only shows that nothing depends on e).
void BM_SkyStep_100Hz_Eccentric(benchmark::State& st) {
  const sky::Epoch epoch = sky::Epoch::parse("2027-06-01T00:00:00Z").value();
  sky::SkyModel model =
      sky::SkyModel::create(epoch, sky::Orbit::fromElements(sky::OrbitModel::J2, {26600.0, 0.74, 63.4, 0, 270, 0}).value())
          .value();
  double t = 0.0;
  for (auto _ : st) {
    benchmark::DoNotOptimize(model.update(t));
    benchmark::DoNotOptimize(model.state());
    t += 0.01;
  }
}
BENCHMARK(BM_SkyStep_100Hz_Eccentric);

// The interpolation alone: t stays inside one segment of both grids.
void BM_SkyStep_NoRefit(benchmark::State& st) {
  sky::SkyModel model = leoSky();
  double t = 100.0;
  for (auto _ : st) {
    benchmark::DoNotOptimize(model.update(t));
    benchmark::DoNotOptimize(model.state());
    t = t < 110.0 ? t + 0.01 : 100.0;
  }
}
BENCHMARK(BM_SkyStep_NoRefit);

// The scenario with the Sun, the Moon and the Earth as cones
// (scenarios/leo_star_tracker.toml; its period is 0.1 s).
Problem leoStarTrackerProblem() {
  return loadScenario(std::string(KEEPOUT_SOURCE_DIR) + "/scenarios/leo_star_tracker.toml", {});
}

// What the sky adds to one control step of the simulator (src/sim/
// simulator.cpp) with three body cones and one RK4 step per period: the
// Environment at t (the sky's update and the three cones set from it,
// placeBodyCones), the law fed those cones (setCones, LawStage), and the
// Environment at the RK4 step's end, where the margins are measured: the
// simulator evaluates it at t_(k+1) itself, so the next control instant
// finds it there and does not evaluate it again. range(0) is the control
// rate [Hz].
void BM_SkyControlStep_ThreeBodies(benchmark::State& st) {
  const Problem p = leoStarTrackerProblem();
  Environment env(p);
  const std::unique_ptr<AttitudeController> law = makeController(p.controller, p.cones).value();
  const double T = 1.0 / static_cast<double>(st.range(0));
  long k = 0;
  for (auto _ : st) {
    const double t = static_cast<double>(k) * T;  // as the simulator forms t_k
    env.step(t);
    benchmark::DoNotOptimize(law->setCones(env.cones(), t));
    env.step(static_cast<double>(k + 1) * T);  // the period's end: t_(k+1)
    benchmark::DoNotOptimize(env.cones());
    ++k;
  }
}
BENCHMARK(BM_SkyControlStep_ThreeBodies)->Arg(10)->Arg(100);

// One Environment step alone: the sky's update and the three cones.
void BM_SkyEnvironmentStep_ThreeBodies(benchmark::State& st) {
  const Problem p = leoStarTrackerProblem();
  Environment env(p);
  const double T = 1.0 / static_cast<double>(st.range(0));
  double t = 0.0;
  for (auto _ : st) {
    env.step(t);
    benchmark::DoNotOptimize(env.cones());
    t += T;
  }
}
BENCHMARK(BM_SkyEnvironmentStep_ThreeBodies)->Arg(10)->Arg(100);

// What the moving sky adds inside the law's update (ftsmc-tracking on the
// scenario's three body cones at its start): range(0) = 0, the cones frozen
// where they are at t = 0 (their rates zeroed: the law forms them in the
// desired frame once, and caches them); 1, the sky's cones with their
// rates, as setCones hands them over (the law forms them in the desired
// frame at every update, and the rates' terms of T30-T34 are non-zero).
void BM_ControlUpdate_LeoStarTracker(benchmark::State& st) {
  const Problem p = leoStarTrackerProblem();
  ConeSet cones = p.cones;
  if (st.range(0) == 0)
    for (int i = 0; i < cones.size(); ++i) {
      ConeMotion still;
      still.axis = cones[i].zoneAxis();
      still.half_angle = cones[i].zoneHalfAngle();
      benchmark::DoNotOptimize(cones.setMotion(i, still));
    }
  const std::unique_ptr<AttitudeController> law = makeController(p.controller, cones).value();
  const AttitudeState x{p.initial.R_NB, Vec3(0.002, -0.001, 0.0015)};  // the start, turning
  const AttitudeReference ref = p.referenceAt(0.0);
  if (law->update(x, ref, 0.0).diag.status != DomainStatus::Ok) st.SkipWithError("the start is outside the law's domain");
  for (auto _ : st) {
    ControlOutput u = law->update(x, ref, 0.0);
    benchmark::DoNotOptimize(u);
  }
}
BENCHMARK(BM_ControlUpdate_LeoStarTracker)->Arg(0)->Arg(1);

// What the interpolation saves: the direct sky (ERFA's series at t, with
// the bodies' accelerations by differences, and the analytic orbit).
void BM_SkyExact(benchmark::State& st) {
  const sky::SkyModel model = leoSky();
  double t = 0.0;
  for (auto _ : st) {
    benchmark::DoNotOptimize(model.exact(t));
    t += 0.01;
  }
}
BENCHMARK(BM_SkyExact)->Unit(benchmark::kMicrosecond);

// One body knot: TDB, the Sun (epv00) and the Moon (three moon98).
void BM_SkyBodyKnot(benchmark::State& st) {
  const sky::Epoch epoch = sky::Epoch::parse("2027-06-01T00:00:00Z").value();
  double t = 0.0;
  for (auto _ : st) {
    benchmark::DoNotOptimize(sky::sunGeocentric(epoch.tdb(t)));
    benchmark::DoNotOptimize(sky::moonGeocentric(epoch.tt(t)));
    t += 600.0;
  }
}
BENCHMARK(BM_SkyBodyKnot)->Unit(benchmark::kMicrosecond);

// The analytic orbit at one t (an orbit knot): Kepler's equation and the
// secular rotations.
void BM_OrbitAt(benchmark::State& st) {
  const sky::Orbit orbit = sky::Orbit::fromElements(sky::OrbitModel::J2, {26600.0, 0.74, 63.4, 0, 270, 0}).value();
  double t = 0.0;
  for (auto _ : st) {
    benchmark::DoNotOptimize(orbit.at(t));
    t += 0.01;
  }
}
BENCHMARK(BM_OrbitAt);

}  // namespace
