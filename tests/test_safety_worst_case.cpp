// The safety filter's worst case (docs/safety.md, "The bounds of the
// filter's loops"). A search over states, law torques and cones
// (safety_search.hpp: random starts, a seeded local search and a compass
// search, fixed seeds) drives the filter to the most work each count can
// take; no state is picked by hand. Oracles:
//  * each loop's own bound (limits.hpp), and the argument behind it: the
//    projection ends before its cap, with at most kBoxRowsQpStepsPerAddition
//    steps per addition, and a cone adds at most kSafetyRowsPerCone rows;
//  * apply() itself: applyCounted() gives its answer bit for bit;
//  * S7: a step whose hold bound is not proven brakes, and the braking
//    torque is the exact minimiser over the box (its KKT conditions).
// The search must also reach the deep paths (all three passes, an unproven
// hold bound, S7's patterns), so that the bounds are checked where they bind.

#include <gtest/gtest.h>

#include <cstdio>

#include "keepout/limits.hpp"
#include "safety_search.hpp"

using namespace keepout;

namespace {

constexpr std::uint64_t kWorstCaseSeed = 20261222;

// The bounds every step keeps, in double or float.
void expectWorkWithinBounds(const worst::Setting& s, const SafetyWork& w, bool hold_brakes, bool infeasible) {
  EXPECT_LE(w.cones_formed, s.n_cones);
  EXPECT_LE(w.cones_kept, w.cones_formed);
  EXPECT_LE(w.hold_bounds, 1 + limits::kSafetyHoldPasses);
  EXPECT_LE(w.hold_iterations, limits::kSafetyHoldIterations);
  EXPECT_LE(w.rows_builds, limits::kSafetyHoldPasses);
  EXPECT_LE(w.qp_solves, limits::kSafetyHoldPasses);
  EXPECT_LE(w.rows, limits::kSafetyRowsPerCone * w.cones_kept);
  EXPECT_LE(w.braking_patterns, limits::kBoxPatterns);
  // The projection ended on its own, not at its cap, and each addition took
  // at most three drops.
  EXPECT_LT(w.qp_additions, limits::kBoxRowsQpAdditionsPerConstraint * (limits::kBoxFaces + w.rows));
  EXPECT_LE(w.qp_iterations, w.qp_solves * limits::kBoxRowsQpStepsPerAddition * (w.qp_additions + 1));
  if (hold_brakes) {
    EXPECT_TRUE(infeasible) << "an unproven hold bound must brake";
  }
}

// S7's answer is the minimiser of u^T J^-1 u / 2 + c^T u over the box: at
// it no feasible direction of the box lowers the cost (checked along each
// axis, independently of the patterns that found it).
void expectBrakingMinimisesOverBox(const worst::Setting& s, const worst::Instance& in, const SafetyStep& step,
                        const SafetyFilter& f) {
  int cone = -1;
  f.barrier(in.x, &cone);
  ASSERT_GE(cone, 0);
  const ConeApproach k = coneApproach(in.cones_N, cone, s.cfg.buffer_rad, in.x);
  const Mat3 H = s.inertia_B.inverse();
  const Vec3 c = in.x.omega_BN_B / s.period + 0.5 * s.env.guaranteedBrake() * (H * k.n_B);
  const Vec3 grad = H * step.tau_B + c;
  const Vec3& U = s.env.max_torque_B;
  for (int a = 0; a < 3; ++a) {
    const double scale = std::abs(c[a]) + (H * step.tau_B).cwiseAbs()[a] + 1e-300;
    if (step.tau_B[a] > -U[a]) {
      EXPECT_LE(grad[a], 1e-9 * scale) << "axis " << a << ": lowering u_a lowers the cost";
    }
    if (step.tau_B[a] < U[a]) {
      EXPECT_GE(grad[a], -1e-9 * scale) << "axis " << a << ": raising u_a lowers the cost";
    }
  }
}

struct DeepestWork {
  int passes = 0, hold_iterations_proven = 0, qp_steps = 0, rows = 0, patterns = 0;
  bool unproven_brakes = false;
};

void searchWorstCases(const char* name, const worst::Setting& s, DeepestWork& deep) {
  for (const worst::Score which : worst::kAllScores) {
    SCOPED_TRACE(std::string(name) + ", score " + worst::toString(which));
    const worst::Found found = worst::search(s, which, kWorstCaseSeed);
    EXPECT_EQ(found.mismatches, 0) << "applyCounted differed from apply() at some point";
    const worst::Evaluated& e = found.best;
    const SafetyWork& w = e.work;
    expectWorkWithinBounds(s, w, w.hold_unproven, e.step.infeasible);
    const worst::Instance in = worst::decode(s, e.point);
    const SafetyFilter f = SafetyFilter::make(s.cfg, in.cones_N, s.inertia_B, s.env, s.period).value();
    if (e.step.infeasible) expectBrakingMinimisesOverBox(s, in, e.step, f);
    // The float filter at the same point, rounded once.
    const Result<SafetyFilterT<float>> ff = SafetyFilterT<float>::make(s.cfg, in.cones_N, s.inertia_B, s.env, s.period);
    ASSERT_TRUE(ff.ok());
    SafetyWork wf;
    const SafetyStepT<float> sf = ff->applyCounted(in.x.cast<float>(), in.tau_nom_B.cast<float>(), 0.0f, wf);
    expectWorkWithinBounds(s, wf, wf.hold_unproven, sf.infeasible);
    std::printf("[ worst    ] %-22s %-15s formed %2d kept %2d rows %2d x %d, qp %d solves %3d steps (%2d additions), "
                "hold %d x %d it%s, patterns %2d  (%d points)\n",
                name, worst::toString(which), w.cones_formed, w.cones_kept, w.rows, w.rows_builds, w.qp_solves,
                w.qp_iterations, w.qp_additions, w.hold_bounds, w.hold_iterations, w.hold_unproven ? " unproven" : "",
                w.braking_patterns, found.evaluations);
    deep.passes = std::max(deep.passes, w.qp_solves);
    if (!w.hold_unproven) deep.hold_iterations_proven = std::max(deep.hold_iterations_proven, w.hold_iterations);
    deep.unproven_brakes = deep.unproven_brakes || (w.hold_unproven && e.step.infeasible);
    deep.qp_steps = std::max(deep.qp_steps, w.qp_iterations);
    deep.rows = std::max(deep.rows, w.rows);
    deep.patterns = std::max(deep.patterns, w.braking_patterns);
  }
}

}  // namespace

// Example 2's body and the benchmarks' envelope, with 1, 3, 8 and 16 cones.
TEST(SafetyWorstCase, EveryCountStaysWithinItsBoundAtTheWorstStatesFound) {
  DeepestWork deep;
  for (const int n : {1, 3, 8, kMaxCones}) {
    const std::string name = "example2, " + std::to_string(n) + " cones";
    searchWorstCases(name.c_str(), worst::example2Setting(n), deep);
  }
  // The search reaches the deep paths, so the bounds above are checked where
  // they bind: all three passes, a hold bound proven after an iteration
  // (Example 2's body needs one only at 69 to 83 rad/s), an unproven one
  // (which brakes), and drops in the projection.
  EXPECT_EQ(deep.passes, limits::kSafetyHoldPasses);
  EXPECT_GE(deep.hold_iterations_proven, 1);
  EXPECT_TRUE(deep.unproven_brakes);
  EXPECT_GT(deep.qp_steps, limits::kBoxRowsQpStepsPerAddition);
  EXPECT_GT(deep.rows, 2 * 3) << "some cone kept three rows";
}

// A body off its principal axes, a larger box and disturbance, a buffer and
// a faster alpha: S7's exact minimiser then tries its patterns (with a
// diagonal inertia the clipped point is exact), and the rows change.
TEST(SafetyWorstCase, AnInertiaOffItsPrincipalAxesStaysWithinTheBoundsToo) {
  worst::Setting s = worst::example2Setting(3);
  const Mat3 Q = so3::exp(Vec3(0.4, -0.3, 0.5));
  s.inertia_B = Q * s.inertia_B * Q.transpose();
  s.inertia_B = 0.5 * (s.inertia_B + s.inertia_B.transpose()).eval();
  s.env.max_torque_B = Vec3(2.0, 1.0, 1.5);
  s.env.disturbance_bound = 0.3;
  s.cfg.buffer_rad = 0.02;
  s.cfg.alpha = 20.0;
  DeepestWork deep;
  searchWorstCases("rotated inertia, 3", s, deep);
  EXPECT_GE(deep.patterns, 1) << "S7's patterns were tried";
}
