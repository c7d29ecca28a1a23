// The worst case in instructions (docs/performance.md, "The worst case in
// instructions"): the driver that scripts/worst_case_instructions.py runs,
// natively to search and under valgrind's callgrind to count.
//
//   keepout_worst_case_driver search N_CONES
//       runs the search of tests/safety_search.hpp (every score, fixed
//       seed) for the filter with N_CONES cones on Example 2's body and the
//       benchmarks' envelope, and prints one case line per score.
//   keepout_worst_case_driver measure < CASES
//       reads case lines and runs each once unmeasured, then once between
//       callgrind's client requests (a zeroed count, collection toggled on
//       and off, a dump named by the case), so that each dump holds one
//       case's instructions and nothing of the setup. Natively the requests
//       do nothing. Prints "steps LABEL N" for the cases that replay a run,
//       and for the filter's runs "passes LABEL ACTIVE S0 S1 S2 S3": its
//       active steps, and how many steps took 0, 1, 2 and 3 solves.
//
// Case lines (the u are coordinates in [0, 1], as %a hexadecimal floats):
//   filter LABEL N_CONES u...     one apply() at the point (safety_search.hpp's decode)
//   law LABEL LAW u0..u5          one update of LAW (the filtered Example 2) at the state
//                                 (lawState: u0-2 the attitude, u3-5 the rate), its
//                                 desired frame new since the last update
//   law-fixed LABEL LAW u0..u5    the same with the desired frame of the last update
//   filter-run LABEL N_CONES      apply() at every step of a filtered run, in order
//   law-run LABEL LAW             the law's update at every step of its filtered run
// The runs: Example 2 at 1 N*m with the benchmarks' small disturbance (its
// three cones; with 8, five more off its path), and Example 1 at 1 N*m for
// one cone.

#include <valgrind/callgrind.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <memory>
#include <numbers>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "keepout/control/law.hpp"
#include "keepout/io/loader.hpp"
#include "keepout/limits.hpp"
#include "keepout/simulation/checked.hpp"
#include "keepout/simulation/simulator.hpp"
#include "safety_search.hpp"

using namespace keepout;

namespace {

// The benchmarks' filtered Example 2 (bench/bench_control.cpp, filteredExample2).
std::vector<Override> filtered(const std::string& law) {
  return {{"actuator.max_torque", "[1, 1, 1]"},
          {"safety.filter", "\"cbf\""},
          {"controller.law", "\"" + law + "\""},
          {"disturbance.model", "\"sinusoid\""},
          {"disturbance.amplitude", "[0.05, 0.05, 0.05]"},
          {"disturbance.frequency", "[0.6283185307179586, 0.3141592653589793, 0.15707963267948966]"},
          {"disturbance.phase", "[0, 1.5707963267948966, 0]"},
          {"disturbance.bound", "0.1"}};
}

Scenario load(const char* file, const std::vector<Override>& o) {
  return loadScenario(std::string(KEEPOUT_SOURCE_DIR) + "/scenarios/" + file, o);
}

// The run whose steps are the filter's typical ones, with n cones.
Scenario filterRunScenario(int n_cones) {
  if (n_cones == 1) return load("example1.toml", {{"actuator.max_torque", "[1, 1, 1]"}, {"safety.filter", "\"cbf\""}});
  Scenario sc = load("example2.toml", filtered("ftsmc"));
  if (n_cones == 8) {
    // Five more 10 deg cones, each at least 50 deg from the boresight at the
    // start and at the goal, so that the run still settles.
    const Vec3 g_start = sc.initial.R_NB * sc.cones.boresight();
    const Vec3 g_goal = sc.referenceAt(0.0).R_ND * sc.cones.boresight();
    for (int k = 0, added = 0; added < 5 && k < 400; ++k) {
      const Vec3 y = so3::exp(Vec3(0.37 * k, 1.1 + 0.53 * k, -0.71 * k)) * Vec3::UnitX();
      if (std::acos(std::clamp(y.dot(g_start), -1.0, 1.0)) < 50.0 * std::numbers::pi / 180.0) continue;
      if (std::acos(std::clamp(y.dot(g_goal), -1.0, 1.0)) < 50.0 * std::numbers::pi / 180.0) continue;
      checked(sc.cones.add(checked(Cone::fromAxisAngle(y, 10.0 * std::numbers::pi / 180.0))));
      ++added;
    }
  }
  if (sc.cones.size() != n_cones) throw std::invalid_argument("filter-run: 1, 3 or 8 cones");
  return sc;
}

// A law's state from six coordinates in [0, 1]: the attitude's rotation
// vector (each component in [-pi, pi] / sqrt 3), then |omega| log-uniform in
// [1e-4, 1] rad/s and its direction.
AttitudeState lawState(const std::vector<double>& u) {
  constexpr double pi = std::numbers::pi;
  AttitudeState x;
  x.R_NB = so3::exp(pi * Vec3(2.0 * u[0] - 1.0, 2.0 * u[1] - 1.0, 2.0 * u[2] - 1.0) / std::sqrt(3.0));
  x.omega_BN_B = 1e-4 * std::pow(1e4, u[3]) * worst::unitFrom(pi * u[4], 2.0 * pi * u[5], Vec3::UnitZ());
  return x;
}

// What a measured call returns is stored here, so that no call is dropped.
volatile double g_sink = 0.0;

// Everything else (loading, simulating, the search) runs uninstrumented:
// valgrind --instr-atstart=no, and instrumentation only around a case.
template <class F>
void measured(const std::string& label, F&& f) {
  CALLGRIND_START_INSTRUMENTATION;
  f();  // unmeasured: lazy binding and first-touch work stay out of the count
  CALLGRIND_ZERO_STATS;
  CALLGRIND_TOGGLE_COLLECT;
  f();
  CALLGRIND_TOGGLE_COLLECT;
  CALLGRIND_DUMP_STATS_AT(label.c_str());
  CALLGRIND_STOP_INSTRUMENTATION;
}

std::vector<double> readCoordinates(std::istringstream& in) {
  std::vector<double> u;
  for (std::string tok; in >> tok;) u.push_back(std::strtod(tok.c_str(), nullptr));
  return u;
}

void filterCase(const std::string& label, int n, const std::vector<double>& u) {
  const worst::Setting s = worst::example2Setting(n);
  worst::Point p;
  for (std::size_t j = 0; j < u.size() && j < p.u.size(); ++j) p.u[j] = u[j];
  const worst::Instance in = worst::decode(s, p);
  const SafetyFilter f = checked(SafetyFilter::make(s.cfg, in.cones_N, s.inertia_B, s.env, s.period), label);
  measured(label, [&] {
    g_sink = f.apply(in.x, in.tau_nom_B).tau_B.x();
  });
}

// One law on the filtered Example 2, loaded once per driver run.
struct LawOnExample2 {
  Scenario sc;
  std::unique_ptr<AttitudeController> ctrl;
};

LawOnExample2& lawOnExample2(const std::string& law) {
  static std::vector<std::pair<std::string, std::unique_ptr<LawOnExample2>>> loaded;
  for (auto& [name, l] : loaded)
    if (name == law) return *l;
  auto l = std::make_unique<LawOnExample2>();
  l->sc = load("example2.toml", filtered(law));
  l->ctrl = checked(makeController(l->sc.controller, l->sc.cones));
  loaded.emplace_back(law, std::move(l));
  return *loaded.back().second;
}

void lawCase(const std::string& label, const std::string& law, const std::vector<double>& u, bool new_frame) {
  LawOnExample2& l = lawOnExample2(law);
  const AttitudeState x = lawState(u);
  // A turning reference; with new_frame, a new desired frame at every call:
  // the laws then form the cones' desired-frame copy each time (their cache
  // misses), as on a tracked path.
  AttitudeReference ref[2] = {l.sc.referenceAt(0.0), l.sc.referenceAt(0.0)};
  for (AttitudeReference& r : ref) {
    r.omega_DN_D = Vec3(0.01, -0.02, 0.015);        // [rad/s]
    r.omega_dot_DN_D = Vec3(1e-4, 2e-4, -1e-4);     // [rad/s^2]
  }
  if (new_frame) ref[1].R_ND = ref[0].R_ND * so3::exp(Vec3(1e-3, -2e-3, 1e-3));
  int call = 0;
  l.ctrl->reset();
  measured(label, [&] {
    const int k = call++;
    g_sink = l.ctrl->update(x, ref[k % 2], 0.01 * k).tau_B.x();
  });
}

void runCase(const std::string& label, const Scenario& sc, bool law) {
  const std::vector<TrajectorySample> run = simulate(sc).samples;
  const SafetyFilter f = checked(
      SafetyFilter::make(sc.safety, sc.cones, sc.inertia_B, brakingEnvelope(sc), sc.sim.control_period), label);
  const std::unique_ptr<AttitudeController> ctrl = checked(makeController(sc.controller, sc.cones));
  std::vector<AttitudeState> x(run.size());
  std::vector<AttitudeReference> ref(run.size());
  for (std::size_t k = 0; k < run.size(); ++k) {
    x[k] = {so3::fromQuaternion(run[k].q_NB), run[k].omega_B};
    ref[k] = sc.referenceAt(run[k].t);
  }
  measured(label, [&] {
    for (std::size_t k = 0; k < run.size(); ++k)
      g_sink = law ? ctrl->update(x[k], ref[k], run[k].t).tau_B.x() : f.apply(x[k], run[k].tau_nom).tau_B.x();
  });
  std::printf("steps %s %zu\n", label.c_str(), run.size());
  if (law) return;
  // How the filter's steps spread over S5's passes (SafetyWork, unmeasured).
  int active = 0, solves[limits::kSafetyHoldPasses + 1] = {};
  for (std::size_t k = 0; k < run.size(); ++k) {
    SafetyWork w;
    active += f.applyCounted(x[k], run[k].tau_nom, 0.0, w).active ? 1 : 0;
    ++solves[w.qp_solves];
  }
  std::printf("passes %s %d", label.c_str(), active);
  for (const int c : solves) std::printf(" %d", c);
  std::printf("\n");
}

int search(int n) {
  const worst::Setting s = worst::example2Setting(n);
  for (const worst::Score which : worst::kAllScores) {
    // Eight times the test's budget: this search runs once, natively.
    const worst::Found f = worst::search(s, which, 20261222, worst::Budget{4096, 12, 4000});
    std::printf("filter filter%d_%s %d", n, worst::toString(which), n);
    for (int j = 0; j < worst::kStateParams + 3 * n; ++j) std::printf(" %a", f.best.point.u[static_cast<std::size_t>(j)]);
    std::printf("\n");
  }
  return 0;
}

int measure() {
  for (std::string line; std::getline(std::cin, line);) {
    std::istringstream in(line);
    std::string kind, label;
    in >> kind >> label;
    if (kind == "filter") {
      int n = 0;
      in >> n;
      filterCase(label, n, readCoordinates(in));
    } else if (kind == "law" || kind == "law-fixed") {
      std::string law;
      in >> law;
      lawCase(label, law, readCoordinates(in), kind == "law");
    } else if (kind == "filter-run") {
      int n = 0;
      in >> n;
      runCase(label, filterRunScenario(n), false);
    } else if (kind == "law-run") {
      std::string law;
      in >> law;
      runCase(label, load("example2.toml", filtered(law)), true);
    } else if (!kind.empty()) {
      std::fprintf(stderr, "keepout_worst_case_driver: unknown case '%s'\n", kind.c_str());
      return 2;
    }
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    const std::string mode = argc > 1 ? argv[1] : "";
    if (mode == "search" && argc == 3) return search(std::atoi(argv[2]));
    if (mode == "measure" && argc == 2) return measure();
    std::fprintf(stderr, "usage: keepout_worst_case_driver search N_CONES | measure < CASES\n");
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "keepout_worst_case_driver: %s\n", e.what());
    return 1;
  }
}
