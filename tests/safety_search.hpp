#pragma once
// The search for the safety filter's worst states (docs/safety.md, "The
// bounds of the filter's loops"). A point is a state, a law's torque and a
// set of cones; the search maximises one score of the filter's work counts
// (SafetyWork) by random starts, then a seeded local search from the best
// of them, then a deterministic compass search. No state is picked by hand.
// Shared by tests/test_safety_worst_case.cpp, which checks the counts of the
// states it finds against the bounds of limits.hpp, and by
// bench/worst_case_driver.cpp, which measures their instruction counts
// under callgrind. Deterministic: keepout::RunRng streams with fixed seeds,
// no implementation-defined standard distribution.

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <numbers>
#include <vector>

#include "keepout/control/safety_filter.hpp"
#include "keepout/geometry/so3.hpp"
#include "keepout/random/rng.hpp"

namespace keepout::worst {

// The draws keep to the cones' domain (a unit axis, a half-angle in (0, pi))
// and to at most kMaxCones cones, so a refusal is a bug of the search itself:
// the test or the driver stops there (this header serves both, without gtest).
inline void addCone(ConeSet& set, const Vec3& axis_N, double half_angle_rad) {
  const Result<Cone> c = Cone::fromAxisAngle(axis_N, half_angle_rad);
  if (!c || !set.add(*c)) std::abort();
}

/// The fixed part of a search: the body, the envelope, the filter's
/// settings and the number of cones.
struct Setting {
  Mat3 inertia_B = Vec3(250.0, 400.0, 300.0).asDiagonal();  // Example 2's [kg*m^2]
  BrakingEnvelope env;                                       // the box and d_bar
  SafetyConfig cfg;
  double period = 0.01;   // control period [s]
  int n_cones = 3;
  double w_min = 1e-4;    // |omega| is searched log-uniformly in [w_min, w_max] [rad/s]
  double w_max = 200.0;   // past the rates where S5's hold bound is proven (about 80 rad/s here)
};

/// The benchmarks' case (bench/bench_control.cpp): Example 2's inertia, a
/// 1 N*m box and d_bar = 0.1 N*m, T = 0.01 s, alpha = 1 /s, no buffer.
inline Setting example2Setting(int n_cones) {
  Setting s;
  s.env.max_torque_B = Vec3::Ones();
  s.env.disturbance_bound = 0.1;
  s.cfg.enabled = true;
  s.n_cones = n_cones;
  return s;
}

/// A point: every coordinate in [0, 1], mapped to its range by decode().
/// 0-2 the rate (log |omega|, its direction), 3-5 the law's torque, 6-8 the
/// attitude, then per cone its axis (angle from the boresight, azimuth) and
/// half-angle.
inline constexpr int kStateParams = 9;
inline constexpr int kParams = kStateParams + 3 * kMaxCones;
struct Point {
  std::array<double, kParams> u{};
};

/// The filter's problem at a point.
struct Instance {
  ConeSet cones_N;
  AttitudeState x;
  Vec3 tau_nom_B = Vec3::Zero();  // [N*m]
};

inline Vec3 unitFrom(double polar, double azimuth, const Vec3& pole) {
  const Vec3 e1 = pole.unitOrthogonal(), e2 = pole.cross(e1);
  return std::cos(polar) * pole + std::sin(polar) * (std::cos(azimuth) * e1 + std::sin(azimuth) * e2);
}

inline Instance decode(const Setting& s, const Point& p) {
  constexpr double pi = std::numbers::pi;
  const auto& u = p.u;
  Instance in;
  const double w = s.w_min * std::pow(s.w_max / s.w_min, u[0]);  // [rad/s]
  in.x.omega_BN_B = w * unitFrom(pi * u[1], 2.0 * pi * u[2], Vec3::UnitZ());
  const Vec3& U = s.env.max_torque_B;
  for (int k = 0; k < 3; ++k) in.tau_nom_B[k] = (3.0 * u[static_cast<std::size_t>(3 + k)] - 1.5) * U[k];
  in.x.R_NB = so3::exp(pi * Vec3(2.0 * u[6] - 1.0, 2.0 * u[7] - 1.0, 2.0 * u[8] - 1.0) / std::sqrt(3.0));
  const Vec3 g_B = in.cones_N.boresight();
  for (int i = 0; i < s.n_cones; ++i) {
    const std::size_t b = static_cast<std::size_t>(kStateParams + 3 * i);
    const Vec3 y_B = unitFrom(pi * u[b], 2.0 * pi * u[b + 1], g_B);
    addCone(in.cones_N, in.x.R_NB * y_B, 0.02 + 0.58 * u[b + 2]);  // 1.1 to 34 deg
  }
  return in;
}

/// What a search maximises. Each score is one count, with the others that
/// lead to it as tie-breaks; Total weighs every count by its rough cost in
/// instructions.
enum class Score { QpSteps, Passes, HoldIterations, HoldUnproven, Rows, Braking, Total };
inline constexpr Score kAllScores[] = {Score::QpSteps, Score::Passes,  Score::HoldIterations, Score::HoldUnproven,
                                       Score::Rows,    Score::Braking, Score::Total};

inline const char* toString(Score s) {
  switch (s) {
    case Score::QpSteps: return "qp_steps";
    case Score::Passes: return "passes";
    case Score::HoldIterations: return "hold_iterations";
    case Score::HoldUnproven: return "hold_unproven";
    case Score::Rows: return "rows";
    case Score::Braking: return "braking";
    case Score::Total: return "total";
  }
  return "?";
}

inline long score(const SafetyWork& w, Score which) {
  switch (which) {
    case Score::QpSteps: return 1000L * w.qp_iterations + w.rows;
    case Score::Passes: return 1000L * w.qp_solves + 100L * w.rows_builds + w.qp_iterations;
    case Score::HoldIterations: return w.hold_unproven ? 0 : w.hold_iterations;  // the most iterations of a proven bound
    case Score::HoldUnproven: return (w.hold_unproven ? 100L : 0L) + w.hold_iterations;
    case Score::Rows: return 100L * w.rows + w.cones_kept;
    case Score::Braking: return 1000L * w.braking_patterns + w.qp_iterations;
    case Score::Total:
      return 150L * w.cones_formed + 150L * w.cones_kept + 40L * w.rows * w.rows_builds + 60L * w.qp_iterations +
             120L * w.braking_patterns + 10L * w.hold_iterations * w.hold_bounds + 100L * w.qp_solves;
  }
  return 0;
}

/// One evaluated point.
struct Evaluated {
  Point point;
  SafetyWork work;
  SafetyStep step;
  long score = -1;
  bool same_as_apply = true;  // applyCounted gave apply()'s answer bit for bit
};

inline Evaluated evaluate(const Setting& s, const Point& p, Score which) {
  const Instance in = decode(s, p);
  Evaluated e;
  e.point = p;
  const Result<SafetyFilter> f = SafetyFilter::make(s.cfg, in.cones_N, s.inertia_B, s.env, s.period);
  if (!f) return e;  // not reached: the settings are valid
  e.step = f->applyCounted(in.x, in.tau_nom_B, 0.0, e.work);
  const SafetyStep plain = f->apply(in.x, in.tau_nom_B);
  e.same_as_apply = (plain.tau_B.array() == e.step.tau_B.array()).all() && plain.h_min == e.step.h_min &&
                    plain.cone == e.step.cone && plain.active == e.step.active &&
                    plain.infeasible == e.step.infeasible && plain.clipped == e.step.clipped;
  e.score = score(e.work, which);
  return e;
}

/// How long a search runs.
struct Budget {
  int random_points = 512;  // random starts drawn
  int climbs = 6;           // the best of them climbed
  int steps = 2000;         // local-search steps per climb
};

/// The result of a search: its best point, and every point it evaluated
/// that broke a rule (for the test).
struct Found {
  Evaluated best;
  int evaluations = 0;
  int mismatches = 0;  // points where applyCounted and apply() differed
};

namespace detail {

inline int usedParams(const Setting& s) { return kStateParams + 3 * s.n_cones; }

inline void keepBest(Found& f, const Evaluated& e) {
  ++f.evaluations;
  if (!e.same_as_apply) ++f.mismatches;
  if (e.score > f.best.score) f.best = e;
}

// The seeded local search: moves one to three coordinates by a normal step,
// keeps the move when the score does not fall (so that it walks the
// plateaus of the integer counts), and halves the step after 100 moves
// without a gain.
inline Evaluated climb(const Setting& s, Evaluated at, Score which, RunRng& rng, int steps, Found& f) {
  double step = 0.2;
  int stale = 0;
  const int n = usedParams(s);
  for (int it = 0; it < steps; ++it) {
    Point q = at.point;
    const int moves = 1 + static_cast<int>(rng.next() % 3);
    for (int k = 0; k < moves; ++k) {
      double& c = q.u[static_cast<std::size_t>(rng.next() % static_cast<std::uint64_t>(n))];
      c = std::clamp(c + step * rng.normal(), 0.0, 1.0);
    }
    const Evaluated e = evaluate(s, q, which);
    keepBest(f, e);
    if (e.score >= at.score) {
      stale = e.score > at.score ? 0 : stale + 1;
      at = e;
    } else {
      ++stale;
    }
    if (stale >= 100) {
      step = std::max(0.5 * step, 1e-6);
      stale = 0;
    }
  }
  return at;
}

// The deterministic compass search: each coordinate by +-h, h from 1e-2 to
// 1e-5, kept on a strict gain, until no move gains (or 20 sweeps).
inline void compass(const Setting& s, Evaluated at, Score which, Found& f) {
  const int n = usedParams(s);
  for (double h = 1e-2; h >= 1e-5; h *= 0.1) {
    bool gained = true;
    for (int sweep = 0; gained && sweep < 20; ++sweep) {  // 20 sweeps: the counts' gains end long before
      gained = false;
      for (int j = 0; j < n; ++j) {
        for (const double d : {h, -h}) {
          Point q = at.point;
          double& c = q.u[static_cast<std::size_t>(j)];
          c = std::clamp(c + d, 0.0, 1.0);
          const Evaluated e = evaluate(s, q, which);
          keepBest(f, e);
          if (e.score > at.score) {
            at = e;
            gained = true;
          }
        }
      }
    }
  }
}

}  // namespace detail

/// Maximises the score over points, from random_points random starts (the
/// climbs best of them climbed in turn). Deterministic for a seed.
inline Found search(const Setting& s, Score which, std::uint64_t seed, const Budget& budget = {}) {
  Found f;
  std::vector<Evaluated> starts;
  RunRng draw(seed, static_cast<std::uint64_t>(s.n_cones), 0);
  for (int k = 0; k < budget.random_points; ++k) {
    Point p;
    for (int j = 0; j < detail::usedParams(s); ++j) p.u[static_cast<std::size_t>(j)] = draw.uniform();
    starts.push_back(evaluate(s, p, which));
    detail::keepBest(f, starts.back());
  }
  // The best first; ties keep the order they were drawn in.
  std::stable_sort(starts.begin(), starts.end(),
                   [](const Evaluated& a, const Evaluated& b) { return a.score > b.score; });
  for (int c = 0; c < budget.climbs && c < static_cast<int>(starts.size()); ++c) {
    RunRng rng(seed, static_cast<std::uint64_t>(s.n_cones), static_cast<std::uint64_t>(1 + c));
    detail::compass(s, detail::climb(s, starts[static_cast<std::size_t>(c)], which, rng, budget.steps, f), which, f);
  }
  return f;
}

}  // namespace keepout::worst
