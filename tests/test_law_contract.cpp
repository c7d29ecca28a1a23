// The AttitudeController contract, checked for EVERY law of kAllLaws: the
// suites are parameterised over LawKind, so a law added to kAllLaws is
// covered with no edit here (except its domain in lawDomain(), whose switch
// has no default: -Wswitch flags a new enumerator and the test fails loudly).
//
// Oracles (independent of the law's arithmetic):
//  * each law's documented domain (its header), tabulated in lawDomain();
//  * admissibility of random states from ConeSet::angularMargin (atan2) and
//    1 + tr R_e computed here, never from the law's own status;
//  * a freshly made controller, for reset(); bit-for-bit comparison of every
//    output field (std::bit_cast, so -0.0 != +0.0 and NaN payloads count);
//  * a counting global operator new, for "update() does not allocate";
//  * the law the factory builds from the same spec, for simulate()'s step 0.

#include <gtest/gtest.h>

#include <algorithm>
#include <bit>
#include <cstdint>
#include <cstdlib>
#include <memory>
#include <new>
#include <string>
#include <vector>

#include "keepout/control/law.hpp"
#include "keepout/dynamics/sensors.hpp"
#include "keepout/estimation/mekf.hpp"
#include "keepout/io/loader.hpp"
#include "keepout/keepout.h"
#include "keepout/simulation/simulator.hpp"
#include "keepout/sky/sky_model.hpp"
#include "test_actuators.hpp"
#include "test_scenarios.hpp"
#include "test_support.hpp"

using namespace keepout;

// ---------------------------------------------------------------------------
// Counting global operator new/delete.
//
// These replace the allocation functions for the WHOLE keepout_tests binary
// (every test, gtest itself, libstdc++), so they must be correct and cheap:
// each call bumps a thread_local counter (constinit: no TLS guard, no lazy
// init; per thread, so gtest or library threads cannot perturb a measurement)
// and forwards to std::malloc / std::aligned_alloc; every delete forwards to
// std::free. The throwing forms honour the new_handler and throw
// std::bad_alloc; the nothrow forms return nullptr. Sized and aligned deletes
// are all replaced so that no allocation is freed by a mismatched allocator.
// ---------------------------------------------------------------------------
namespace {
constinit thread_local std::uint64_t g_allocations = 0;

void* rawAlloc(std::size_t n, std::size_t align) noexcept {
  if (n == 0) n = 1;  // new(0) must return a unique non-null pointer
  if (align <= alignof(std::max_align_t)) return std::malloc(n);
  return std::aligned_alloc(align, (n + align - 1) / align * align);  // size: a multiple of align
}

void* allocOrThrow(std::size_t n, std::size_t align) {
  ++g_allocations;
  for (;;) {
    if (void* p = rawAlloc(n, align)) return p;
    const std::new_handler h = std::get_new_handler();
    if (!h) throw std::bad_alloc();
    h();
  }
}

void* allocOrNull(std::size_t n, std::size_t align) noexcept {
  try {
    return allocOrThrow(n, align);
  } catch (...) {
    return nullptr;
  }
}

constexpr std::size_t kPlain = alignof(std::max_align_t);
std::size_t al(std::align_val_t a) { return static_cast<std::size_t>(a); }
}  // namespace

void* operator new(std::size_t n) { return allocOrThrow(n, kPlain); }
void* operator new[](std::size_t n) { return allocOrThrow(n, kPlain); }
void* operator new(std::size_t n, const std::nothrow_t&) noexcept { return allocOrNull(n, kPlain); }
void* operator new[](std::size_t n, const std::nothrow_t&) noexcept { return allocOrNull(n, kPlain); }
void* operator new(std::size_t n, std::align_val_t a) { return allocOrThrow(n, al(a)); }
void* operator new[](std::size_t n, std::align_val_t a) { return allocOrThrow(n, al(a)); }
void* operator new(std::size_t n, std::align_val_t a, const std::nothrow_t&) noexcept { return allocOrNull(n, al(a)); }
void* operator new[](std::size_t n, std::align_val_t a, const std::nothrow_t&) noexcept { return allocOrNull(n, al(a)); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }
void operator delete(void* p, const std::nothrow_t&) noexcept { std::free(p); }
void operator delete[](void* p, const std::nothrow_t&) noexcept { std::free(p); }
void operator delete(void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete(void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }
void operator delete(void* p, std::align_val_t, const std::nothrow_t&) noexcept { std::free(p); }
void operator delete[](void* p, std::align_val_t, const std::nothrow_t&) noexcept { std::free(p); }

namespace {

/// Each law's domain as its header documents it (the oracle of contract 1).
struct LawDomain {
  bool uses_cones = true;         // a boresight inside a cone is outside the domain
  bool excludes_antipode = true;  // tr R_e = -1 is outside the domain
};
LawDomain lawDomain(LawKind k) {
  switch (k) {  // no default: -Wswitch names a law added to LawKind
    case LawKind::Ftsmc: return {true, true};
    case LawKind::FtsmcUnconstrained: return {false, true};  // Psi = Psi_x, cones ignored
    case LawKind::FtsmcTracking: return {true, true};
    case LawKind::KulumaniLee: return {true, false};         // finite on all of SO(3)
    case LawKind::GeometricPd: return {false, false};        // all of SO(3), no cones
  }
  ADD_FAILURE() << "law " << static_cast<int>(k) << ": declare its domain in lawDomain()";
  return {};
}

/// A scenario file with `--set controller.law=<law> --set simulation.duration=1`.
Scenario load(const std::string& file, LawKind law) {
  return kt::scenario(file, {Override{"controller.law", toString(law)}, Override{"simulation.duration", "1"}});
}

/// The spec and cones used by contracts 1-3: Example 2 (three cones) with the
/// law selected, so that every law gets its loader-resolved gains.
struct LawSetup { ControllerSpec spec; ConeSet cones; };
LawSetup setupFor(LawKind law) {
  const Scenario sc = load("example2.toml", law);
  return {sc.controller, sc.cones};
}

/// A random admissible input: every angular margin >= 0.02 rad, the error
/// >= 0.05 (1 + tr R_e) from the antipode, a moving, accelerating reference.
struct Input {
  AttitudeState x;
  AttitudeReference ref;
  double t = 0.0;
  Vec3 z = Vec3::Zero();  // an internal state to install (laws that have one)
};
Input randomInput(kt::Rng& rng, const ConeSet& cones) {
  Input in;
  do {
    in.x.R_NB = kt::randomRotation(rng);
  } while (cones.minAngularMargin(in.x.R_NB) < 0.02);
  do {
    in.ref.R_ND = kt::randomRotation(rng);
  } while (kt::onePlusTrace(in.ref.R_ND.transpose() * in.x.R_NB) < 0.05);
  in.x.omega_BN_B = kt::randomInBall(rng, 0.3);
  in.ref.omega_DN_D = kt::randomInBall(rng, 0.1);
  in.ref.omega_dot_DN_D = kt::randomInBall(rng, 0.02);
  in.t = kt::uniform(rng, 0.0, 100.0);
  in.z = kt::randomInBall(rng, 0.5);
  return in;
}

bool sameBits(double a, double b) { return std::bit_cast<std::uint64_t>(a) == std::bit_cast<std::uint64_t>(b); }
bool sameBits(const Vec3& a, const Vec3& b) {
  return sameBits(a.x(), b.x()) && sameBits(a.y(), b.y()) && sameBits(a.z(), b.z());
}

/// "" when a and b agree bit for bit in every field, else the first field that differs.
std::string firstDifference(const ControlOutput& a, const ControlOutput& b) {
  const ControlDiagnostics &p = a.diag, &q = b.diag;
  if (!sameBits(a.tau_B, b.tau_B)) return "tau_B";
  if (p.status != q.status) return "status";
  if (p.cone != q.cone) return "cone";
  const double ps[] = {p.tr_Re, p.psi, p.psi_x, p.psi_y, p.rho, p.rho_dot, p.gamma, p.h};
  const double qs[] = {q.tr_Re, q.psi, q.psi_x, q.psi_y, q.rho, q.rho_dot, q.gamma, q.h};
  const char* names[] = {"tr_Re", "psi", "psi_x", "psi_y", "rho", "rho_dot", "gamma", "h"};
  for (int i = 0; i < 8; ++i)
    if (!sameBits(ps[i], qs[i])) return names[i];
  const Vec3* pv[] = {&p.e_r, &p.e_w, &p.S, &p.e_r_dot};
  const Vec3* qv[] = {&q.e_r, &q.e_w, &q.S, &q.e_r_dot};
  const char* vnames[] = {"e_r", "e_w", "S", "e_r_dot"};
  for (int i = 0; i < 4; ++i)
    if (!sameBits(*pv[i], *qv[i])) return vnames[i];
  return "";
}

/// Rejected: status != Ok (== want when given), tau_B exactly zero.
void expectRejected(const ControlOutput& o, const std::string& what, const DomainStatus* want = nullptr) {
  EXPECT_NE(o.diag.status, DomainStatus::Ok) << what;
  if (want) { EXPECT_EQ(o.diag.status, *want) << what; }
  EXPECT_TRUE((o.tau_B.array() == 0.0).all()) << what << ": tau_B = " << o.tau_B.transpose();
}

std::string lawName(const testing::TestParamInfo<LawKind>& info) {
  std::string s = toString(info.param);
  std::replace(s.begin(), s.end(), '-', '_');  // gtest names: [A-Za-z0-9_]
  return s;
}

class EveryLaw : public testing::TestWithParam<LawKind> {};

}  // namespace

namespace keepout {  // gtest prints parameters and statuses by name (internal linkage: no ODR clash)
[[maybe_unused]] static void PrintTo(LawKind k, std::ostream* os) { *os << toString(k); }
[[maybe_unused]] static void PrintTo(DomainStatus st, std::ostream* os) { *os << toString(st); }
}  // namespace keepout

// ---- 1. non-finite and inadmissible inputs: a status and zero torque --------

TEST_P(EveryLaw, NonFiniteInputGivesNonFiniteStatusAndZeroTorque) {
  const LawSetup s = setupFor(GetParam());
  const std::unique_ptr<AttitudeController> ctrl = kt::ok(makeController(s.spec, s.cones));
  kt::Rng rng = kt::makeRng(901);
  const DomainStatus nonfinite = DomainStatus::NonFinite;
  int cases = 0;
  for (int k = 0; k < 20; ++k) {
    const Input in = randomInput(rng, s.cones);
    ASSERT_EQ(ctrl->update(in.x, in.ref, in.t).diag.status, DomainStatus::Ok) << "base state " << k;
    for (double bad : {double(NAN), double(INFINITY), -double(INFINITY)}) {
      for (int e = 0; e < 9; ++e) {
        Input a = in, b = in;
        a.x.R_NB(e / 3, e % 3) = b.ref.R_ND(e / 3, e % 3) = bad;
        expectRejected(ctrl->update(a.x, a.ref, a.t), "R_NB(" + std::to_string(e) + ")", &nonfinite);
        expectRejected(ctrl->update(b.x, b.ref, b.t), "R_ND(" + std::to_string(e) + ")", &nonfinite);
        cases += 2;
      }
      for (int j = 0; j < 3; ++j) {
        Input a = in, b = in, c = in;
        a.x.omega_BN_B(j) = b.ref.omega_DN_D(j) = c.ref.omega_dot_DN_D(j) = bad;
        expectRejected(ctrl->update(a.x, a.ref, a.t), "omega_BN_B(" + std::to_string(j) + ")", &nonfinite);
        expectRejected(ctrl->update(b.x, b.ref, b.t), "omega_DN_D(" + std::to_string(j) + ")", &nonfinite);
        expectRejected(ctrl->update(c.x, c.ref, c.t), "omega_dot_DN_D(" + std::to_string(j) + ")", &nonfinite);
        cases += 3;
      }
      if (ctrl->hasInternalState()) {  // a non-finite internal state is a non-finite input too
        ctrl->setInternalState(Vec3(0.0, bad, 0.0));
        expectRejected(ctrl->update(in.x, in.ref, in.t), "internal state", &nonfinite);
        ctrl->reset();
        ++cases;
      }
    }
  }
  kt::report("non-finite inputs rejected with zero torque (count)", cases);
}

TEST_P(EveryLaw, NanTimeGivesStatusAndZeroTorque) {
  const LawSetup s = setupFor(GetParam());
  const std::unique_ptr<AttitudeController> ctrl = kt::ok(makeController(s.spec, s.cones));
  kt::Rng rng = kt::makeRng(902);
  for (double bad : {double(NAN), double(INFINITY)}) {
    int accepted = 0, nan_torque = 0;
    ControlOutput example;
    for (int k = 0; k < 20; ++k) {
      const Input in = randomInput(rng, s.cones);
      const ControlOutput o = ctrl->update(in.x, in.ref, bad);
      nan_torque += !o.tau_B.allFinite();
      if (o.diag.status == DomainStatus::Ok || !(o.tau_B.array() == 0.0).all()) example = o, ++accepted;
    }
    EXPECT_EQ(nan_torque, 0) << "t = " << bad << ": a non-finite torque";
    EXPECT_EQ(accepted, 0) << "of 20 admissible states with t = " << bad << ", " << accepted
                           << " gave a torque; e.g. status " << toString(example.diag.status)
                           << ", tau_B = " << example.tau_B.transpose();
  }
}

TEST_P(EveryLaw, InadmissibleStateGivesStatusAndZeroTorque) {
  const LawDomain dom = lawDomain(GetParam());
  const LawSetup s = setupFor(GetParam());
  const std::unique_ptr<AttitudeController> ctrl = kt::ok(makeController(s.spec, s.cones));
  kt::Rng rng = kt::makeRng(903);
  const DomainStatus inside = DomainStatus::InsideCone, antipodal = DomainStatus::Antipodal;
  int n_inside = 0, n_anti = 0;
  for (int k = 0; k < 60; ++k) {
    const Input in = randomInput(rng, s.cones);
    // the boresight inside cone i (cos margin in [-0.05, 0]: on the boundary
    // included), or exactly down its axis; the reference far from the antipode
    const int i = k % s.cones.size();
    const double m = k % 4 == 0 ? 0.0 : -kt::uniform(rng, 1e-9, 0.05);
    Input a = in;
    a.x.R_NB = kt::placeAtMargin(in.x.R_NB, s.cones, i, m);
    if (k % 5 == 0) a.x.R_NB = kt::placeAtMargin(in.x.R_NB, s.cones, i, s.cones[i].cos_half - 1.0);
    a.ref.R_ND = a.x.R_NB * kt::expq(kt::randomInBall(rng, 2.0));  // 1 + tr R_e >= 2 + 2 cos 2 = 1.17
    ASSERT_LE(kt::marginOf(s.cones, i, a.x.R_NB), 1e-15);
    const ControlOutput o = ctrl->update(a.x, a.ref, a.t);
    if (dom.uses_cones) {
      expectRejected(o, "inside cone " + std::to_string(i) + " at m = " + std::to_string(m), &inside);
      // the cone reported is one the boresight is in (Example 2's cones 1, 2 overlap)
      ASSERT_GE(o.diag.cone, 0);
      EXPECT_LE(kt::marginOf(s.cones, o.diag.cone, a.x.R_NB), 1e-14) << "reported cone " << o.diag.cone;
    } else {
      EXPECT_EQ(o.diag.status, DomainStatus::Ok) << "law ignores cones";
      EXPECT_TRUE(o.tau_B.allFinite());
    }
    ++n_inside;
    // the antipode of the reference, R_e = 2 u u^T - I, admissible for the cones
    Input b = in;
    const Vec3 u = kt::randomUnit(rng);
    b.x.R_NB = in.ref.R_ND * (2.0 * u * u.transpose() - Mat3::Identity());
    if (s.cones.minAngularMargin(b.x.R_NB) < 0.02) continue;
    const ControlOutput p = ctrl->update(b.x, b.ref, b.t);
    if (dom.excludes_antipode) {
      expectRejected(p, "antipodal", &antipodal);
    } else {
      EXPECT_EQ(p.diag.status, DomainStatus::Ok) << "antipode is in this law's domain";
      EXPECT_TRUE(p.tau_B.allFinite());
    }
    ++n_anti;
  }
  EXPECT_GE(n_anti, 20);
  kt::report("inside-cone states checked (count)", n_inside);
  kt::report("antipodal states checked (count)", n_anti);
}

// ---- 2. reset(): idempotent, restores the initial condition ------------------

TEST_P(EveryLaw, ResetIsIdempotentAndRestoresTheFreshController) {
  const LawSetup s = setupFor(GetParam());
  kt::Rng rng = kt::makeRng(904);
  int compared = 0;
  for (int k = 0; k < 20; ++k) {
    const Input x = randomInput(rng, s.cones);
    const std::unique_ptr<AttitudeController> fresh = kt::ok(makeController(s.spec, s.cones));
    const Vec3 z0 = fresh->internalState();
    const ControlOutput o_fresh = fresh->update(x.x, x.ref, x.t);
    ASSERT_EQ(o_fresh.diag.status, DomainStatus::Ok);

    const std::unique_ptr<AttitudeController> c = kt::ok(makeController(s.spec, s.cones));
    c->reset();
    const ControlOutput o1 = c->update(x.x, x.ref, x.t);
    c->reset();
    c->reset();
    const ControlOutput o2 = c->update(x.x, x.ref, x.t);
    EXPECT_EQ(firstDifference(o1, o2), "") << "reset(); vs reset(); reset(); at state " << k;
    EXPECT_EQ(firstDifference(o1, o_fresh), "") << "reset(); vs a fresh controller at state " << k;

    // a trajectory that changes every cache and the internal state: moving
    // references (new R_ND each step), a state inside a cone, a NaN input
    for (int j = 0; j < 8; ++j) {
      Input y = randomInput(rng, s.cones);
      if (j == 3) y.x.R_NB = kt::placeAtMargin(y.x.R_NB, s.cones, 0, -0.01);
      if (j == 5) y.ref.omega_DN_D.x() = NAN;
      if (c->hasInternalState()) c->setInternalState(y.z);
      (void)c->update(y.x, y.ref, y.t);
    }
    if (c->hasInternalState()) {
      c->setInternalState(x.z);
      EXPECT_FALSE(sameBits(c->internalState(), z0)) << "setInternalState did not take";
    }
    c->reset();
    EXPECT_TRUE(sameBits(c->internalState(), z0)) << "internal state after reset: " << c->internalState().transpose();
    const ControlOutput o3 = c->update(x.x, x.ref, x.t);
    EXPECT_EQ(firstDifference(o3, o_fresh), "") << "reset() after a trajectory vs fresh, state " << k;
    c->reset();
    c->reset();
    EXPECT_EQ(firstDifference(c->update(x.x, x.ref, x.t), o_fresh), "") << "double reset after trajectory";
    ++compared;
  }
  kt::report("states compared bit for bit after reset (count)", compared);
}

// ---- 3. update() does not allocate -------------------------------------------

TEST_P(EveryLaw, UpdateDoesNotAllocate) {
  // the counter sees this thread's allocations (guards against an
  // optimised-away or unlinked replacement)
  static void* volatile sink;
  const std::uint64_t before = g_allocations;
  sink = ::operator new(24);
  ::operator delete(sink);
  std::vector<double>* volatile v = new std::vector<double>(7);
  delete v;
  ASSERT_EQ(g_allocations - before, 3u) << "the counting operator new is not in effect";

  const LawSetup s = setupFor(GetParam());
  const std::unique_ptr<AttitudeController> ctrl = kt::ok(makeController(s.spec, s.cones));
  kt::Rng rng = kt::makeRng(905);
  constexpr int kN = 1000;
  std::vector<Input> in;
  in.reserve(kN);
  for (int k = 0; k < kN; ++k) in.push_back(randomInput(rng, s.cones));
  std::vector<DomainStatus> status(kN);
  std::vector<Vec3> rate(kN);

  (void)ctrl->update(in[0].x, in[0].ref, in[0].t);  // warm-up (may fill caches)
  std::uint64_t in_update = 0, in_state = 0;
  for (int k = 0; k < kN; ++k) {  // no gtest macro in here: they allocate
    std::uint64_t n0 = g_allocations;
    if (ctrl->hasInternalState()) {
      ctrl->setInternalState(in[k].z);
      rate[k] = ctrl->internalStateRate(in[k].x, in[k].z, in[k].ref, in[k].t);
    }
    std::uint64_t n1 = g_allocations;
    status[k] = ctrl->update(in[k].x, in[k].ref, in[k].t).diag.status;
    in_update += g_allocations - n1;
    in_state += n1 - n0;
  }
  EXPECT_EQ(in_update, 0u) << "allocations in " << kN << " update() calls";
  EXPECT_EQ(in_state, 0u) << "allocations in setInternalState/internalStateRate";
  for (const Vec3& r : rate) EXPECT_TRUE(r.allFinite()) << "the internal state's rate at an admissible state";
  int ok = 0;
  for (DomainStatus st : status) ok += st == DomainStatus::Ok;
  EXPECT_EQ(ok, kN) << "the random states are admissible: update() ran its full path";
  kt::report("allocations in 1000 update() calls (count)", static_cast<double>(in_update));
}

// ---- 4. the torque is what simulate() applies at step 0 ----------------------

TEST_P(EveryLaw, AtLeastOneScenarioLoads) {
  int loaded = 0;
  for (const char* f : {"example1.toml", "example2.toml", "kulumani_lee_multi_adaptive.toml"}) {
    try {
      (void)load(f, GetParam());
      ++loaded;
    } catch (const ScenarioError& e) {
      std::printf("[ rejected ] %s with %s: %s\n", f, toString(GetParam()), e.what());
    }
  }
  EXPECT_GE(loaded, 1) << "no scenario runs this law: contract 4 is untested for it";
  kt::report("scenarios that load with this law (count)", loaded);
}

class LawOnScenario : public testing::TestWithParam<std::tuple<LawKind, const char*>> {};

TEST_P(LawOnScenario, UpdateEqualsSimulatedTorqueAtStepZero) {
  const auto [law, file] = GetParam();
  Scenario sc;
  try {
    sc = load(file, law);
  } catch (const ScenarioError& e) {
    GTEST_SKIP() << "the loader rejects " << toString(law) << " on " << file << ": " << e.what();
  }
  ASSERT_EQ(sc.controller.law, law);
  const std::unique_ptr<AttitudeController> ctrl = kt::ok(makeController(sc.controller, sc.cones));
  const ControlOutput o = ctrl->update(sc.initial, sc.referenceAt(0.0), 0.0);
  EXPECT_EQ(o.diag.status, DomainStatus::Ok) << "a loaded scenario starts in the law's domain";
  EXPECT_GT(o.tau_B.norm(), 0.0);
  const SimulationResult r = simulate(sc);
  ASSERT_FALSE(r.samples.empty());
  EXPECT_EQ(r.samples[0].t, 0.0);
  EXPECT_EQ(r.samples[0].status, o.diag.status);
  EXPECT_TRUE(sameBits(r.samples[0].tau_cmd, o.tau_B))
      << "update: " << o.tau_B.transpose() << "\nsimulate: " << r.samples[0].tau_cmd.transpose()
      << "\ndifference: " << (r.samples[0].tau_cmd - o.tau_B).transpose();
  kt::report("|tau_cmd(step 0) - update().tau_B| [N m]", (r.samples[0].tau_cmd - o.tau_B).norm());
}

INSTANTIATE_TEST_SUITE_P(LawContract, EveryLaw, testing::ValuesIn(kAllLaws), lawName);

INSTANTIATE_TEST_SUITE_P(
    LawContract, LawOnScenario,
    testing::Combine(testing::ValuesIn(kAllLaws),
                     testing::Values("example1.toml", "example2.toml", "kulumani_lee_multi_adaptive.toml")),
    [](const testing::TestParamInfo<std::tuple<LawKind, const char*>>& p) {
      std::string s = lawName({std::get<0>(p.param), p.index}) + "_" + std::get<1>(p.param);
      return s.substr(0, s.size() - 5);  // drop ".toml"
    });

// ---- 5. the whole step loop allocates nothing after init ----------------------
//
// The estimator and the sensor models (docs/sensing.md) first, on their
// own: a gyro sample, a propagation, and every tenth step a tracker
// measurement and an update. The step loop's cases below run them too.
TEST(Estimation, AllocatesNothing) {
  GyroSim gyro(gyroNoiseFromSpec(0.01, 0.001), Vec3(1e-6, 0.0, -1e-6), 0.02);
  StarTrackerSpec spec;
  spec.sigma_cross = spec.sigma_about = 2.4e-5;
  spec.sun_exclusion = 0.5;
  const StarTrackerSim tracker(spec);
  Mat6 P0 = 1e-6 * Mat6::Identity();
  Mekf f(Mat3::Identity(), Vec3::Zero(), P0, gyroNoiseFromSpec(0.01, 0.001));
  RunRng g(1, 0, 1), t(1, 0, 2);
  const Vec3 omega(0.01, -0.02, 0.005);
  Mat3 R = Mat3::Identity();
  const std::uint64_t n0 = g_allocations;
  for (int i = 1; i <= 1000; ++i) {
    f.propagate(gyro.sample(omega, g), 0.02);
    R = R * so3::exp(0.02 * omega);
    if (i % 10 == 0)
      if (const std::optional<Mat3> m = tracker.measure(R, t)) f.update(*m, tracker.noiseCovariance());
  }
  EXPECT_EQ(g_allocations - n0, 0u) << "allocations in 1000 estimator steps";
  EXPECT_LT(so3::angle(f.attitude().transpose() * R), 1e-3);
}
// The sky's per-step call (docs/sky.md), knot refits included: 100 Hz for
// 1300 s crosses two body knots and twenty orbit knots, then a jump back.
TEST(Sky, UpdateAllocatesNothing) {
  const sky::Epoch epoch = sky::Epoch::parse("2027-06-01T00:00:00Z").value();
  sky::SkyModel model =
      sky::SkyModel::create(epoch, sky::Orbit::circular(sky::OrbitModel::J2, 500.0, 97.4, 0.0, 0.0).value()).value();
  const std::uint64_t n0 = g_allocations;
  bool ok = true;
  for (int i = 0; i <= 130000; ++i) ok = ok && model.update(0.01 * i).ok();
  ok = ok && model.update(5.0).ok();
  EXPECT_EQ(g_allocations - n0, 0u) << "allocations in 130001 sky updates";
  EXPECT_TRUE(ok);
}
//
// simulate()'s step loop: law, safety filter, wheel allocation and limits,
// disturbance, RK4, margins, metrics and, with a kept trajectory, the row
// written into the reserved buffer. The progress callback runs inside the
// loop (about 100 times, at the end of a step), so the counter read there
// brackets every step from the first to the last: no allocation may happen
// between its first and its last in-loop call.
struct LoopCase { const char* file; std::vector<Override> sets; };

class StepLoop : public testing::TestWithParam<std::tuple<LoopCase, bool>> {};

TEST_P(StepLoop, AllocatesNothingAfterInit) {
  const auto& [c, keep] = GetParam();
  std::vector<Override> sets = c.sets;
  sets.push_back({"simulation.duration", "20"});
  const Scenario sc = kt::scenario(c.file, sets);
  std::vector<std::uint64_t> seen;
  seen.reserve(256);  // the test's own bookkeeping must not allocate in the loop
  SimulationOptions opt;
  opt.keep_trajectory = keep;
  opt.progress = [&seen](double f) {
    if (f < 1.0) seen.push_back(g_allocations);  // 1.0 is the call after the loop
  };
  const SimulationResult r = simulate(sc, opt);
  ASSERT_GE(seen.size(), 50u) << "the loop ran " << r.summary.steps << " steps";
  EXPECT_EQ(seen.back() - seen.front(), 0u) << "allocations in the step loop of " << c.file << " over "
                                            << r.summary.steps << " steps";
  if (keep) {
    EXPECT_EQ(r.samples.size(), static_cast<std::size_t>(r.summary.steps / sc.sim.output_every + 1));
  }
}

const LoopCase kLoopCases[] = {
    {"example1.toml", {}},
    {"example2.toml", {{"actuator.max_torque", "[1, 1, 1]"}, {"safety.filter", "\"cbf\""}}},
    {"example1_wheels.toml", {{"safety.filter", "\"cbf\""}}},
    {"smallsat_sun.toml", {{"safety.filter", "\"cbf\""}}},
    {"kulumani_lee_multi_adaptive.toml", {}},
    {"tracking_spin.toml", {{"controller.law", "\"ftsmc-tracking\""}}},
    {"example1_unconstrained.toml", {}},
    {"example2.toml", {{"controller.law", "\"geometric-pd\""}}},
    // several sensors and a keep-in zone, with the filter; turning axes; an imported profile
    {"multi_sensor.toml", {{"actuator.max_torque", "[1, 1, 1]"}, {"safety.filter", "\"cbf\""}}},
    {"multi_sensor_orbit.toml", {}},
    {"profile_scan.toml", {}},
    // the sky (docs/sky.md): the Sun alone; an orbit with the Sun, the Moon and the Earth, on wheels
    {"example1_dated.toml", {}},
    {"leo_star_tracker.toml", {}},
    // what the flight computer sees (docs/sensing.md): the estimator with the filter, a delay and a
    // quantum; with wheels (each motor's torque quantised); with a law's internal state, blind
    {"example2.toml", {{"actuator.max_torque", "[1, 1, 1]"}, {"safety.filter", "\"cbf\""}, {"estimator.type", "\"mekf\""},
                       {"timing.delay_steps", "2"}, {"timing.torque_quantum_Nm", "0.001"}}},
    {"example1_wheels.toml", {{"safety.filter", "\"cbf\""}, {"estimator.type", "\"mekf\""}, {"timing.delay_steps", "1"},
                              {"timing.torque_quantum_Nm", "0.0001"}}},
    {"kulumani_lee_multi_adaptive.toml", {{"estimator.type", "\"mekf\""}, {"simulation.substeps", "2"},
                                          {"sensors.gyro.rate_hz", "20000"},
                                          {"sensors.star_tracker.sun_exclusion_deg", "179"},
                                          {"sensors.star_tracker.sun_direction", "[1, 0, 0]"}}},
};

// A caller's actuator (SimulationOptions::make_actuator) in the same loop:
// the test-only SlewLimitedActuator (tests/test_actuators.hpp), with the
// filter and the estimator, called through the Actuator interface.
TEST(StepLoopCallersActuator, AllocatesNothingAfterInit) {
  const Scenario sc = kt::scenario("example2.toml", {{"actuator.max_torque", "[1, 1, 1]"}, {"safety.filter", "\"cbf\""},
                                                     {"estimator.type", "\"mekf\""}, {"simulation.duration", "20"}});
  std::vector<std::uint64_t> seen;
  seen.reserve(256);
  SimulationOptions opt;
  opt.make_actuator = [](const Problem& p) { return std::make_unique<kt::SlewLimitedActuator>(p, 20.0); };
  opt.progress = [&seen](double f) {
    if (f < 1.0) seen.push_back(g_allocations);
  };
  const SimulationResult r = simulate(sc, opt);
  ASSERT_GE(seen.size(), 50u) << "the loop ran " << r.summary.steps << " steps";
  EXPECT_GT(r.summary.saturated_steps, 0) << "the slew limit never bound";
  EXPECT_EQ(seen.back() - seen.front(), 0u) << "allocations in the step loop over " << r.summary.steps << " steps";
}

INSTANTIATE_TEST_SUITE_P(
    LawContract, StepLoop, testing::Combine(testing::ValuesIn(kLoopCases), testing::Bool()),
    [](const testing::TestParamInfo<std::tuple<LoopCase, bool>>& p) {
      std::string s = std::get<0>(p.param).file;
      s = s.substr(0, s.size() - 5) + "_" + std::to_string(p.index / 2);  // drop ".toml"; the case's number
      return s + (std::get<1>(p.param) ? "_with_trajectory" : "_metrics_only");
    });

// ---- 6. the C interface allocates nothing, at init or after -------------------
//
// keepout.h promises no allocation at all: each law's and the filter's init
// (including a refused config, whose message goes to the caller's buffer),
// update, the internal state and the filter's apply, at random admissible
// inputs on example2's cones.
namespace {
keepout_state toC(const AttitudeState& x) {
  keepout_state c{};
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) c.R_NB[i][j] = x.R_NB(i, j);
    c.omega_BN_B[i] = x.omega_BN_B[i];
  }
  return c;
}
keepout_reference toC(const AttitudeReference& r) {
  keepout_reference c{};
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) c.R_ND[i][j] = r.R_ND(i, j);
    c.omega_DN_D[i] = r.omega_DN_D[i];
    c.omega_dot_DN_D[i] = r.omega_dot_DN_D[i];
  }
  return c;
}
// Every sensor and constraint as a user states it (a keep-in zone's own axis).
keepout_cone_set toC(const ConeSet& s) {
  keepout_cone_set c{};
  c.sensor_count = s.sensorCount();
  for (int k = 0; k < s.sensorCount(); ++k)
    for (int i = 0; i < 3; ++i) c.sensors_B[k][i] = s.boresight(k)[i];
  c.count = s.size();
  for (int k = 0; k < s.size(); ++k) {
    for (int i = 0; i < 3; ++i) c.cones[k].axis_N[i] = s[k].zoneAxis()[i];
    c.cones[k].half_angle_rad = s[k].zoneHalfAngle();
    c.cones[k].kind = s[k].kind == ConstraintKind::KeepIn ? KEEPOUT_KEEP_IN : KEEPOUT_KEEP_OUT;
    c.cones[k].sensor = s[k].sensor;
    for (int i = 0; i < 3; ++i) c.cones[k].axis_rate_N[i] = s[k].axis_rate[i];
  }
  return c;
}
}  // namespace

TEST(CApi, AllocatesNothingAtInitOrAfter) {
  const LawSetup s = setupFor(LawKind::Ftsmc);
  const keepout_cone_set cones = toC(s.cones);
  kt::Rng rng = kt::makeRng(906);
  constexpr int kN = 300;
  std::vector<Input> in;
  in.reserve(kN);
  for (int k = 0; k < kN; ++k) in.push_back(randomInput(rng, s.cones));
  std::vector<int> status(3 * kN);
  char error[256];

  const std::uint64_t n0 = g_allocations;
  keepout_ftsmc_config f;
  keepout_ftsmc_config_default(&f);
  keepout_kulumani_lee_config k{};
  keepout_geometric_pd_config g{};
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) k.inertia_B[i][j] = g.inertia_B[i][j] = f.inertia_B[i][j];
  keepout_law laws[3];
  int init = keepout_law_init_ftsmc(&laws[0], &f, &cones, error, sizeof error);
  init |= keepout_kulumani_lee_config_default(&k) | keepout_law_init_kulumani_lee(&laws[1], &k, &cones, error, sizeof error);
  init |= keepout_geometric_pd_config_default(&g) | keepout_law_init_geometric_pd(&laws[2], &g, error, sizeof error);
  keepout_safety_config sc{};
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) sc.inertia_B[i][j] = f.inertia_B[i][j];
    sc.max_torque_B[i] = 1.0;
  }
  sc.disturbance_bound = 0.1;
  sc.alpha = 1.0;
  sc.control_period = 0.01;
  keepout_safety_filter filter;
  init |= keepout_safety_filter_init(&filter, &sc, &cones, error, sizeof error);
  keepout_ftsmc_config bad = f;
  bad.q1 = 0.5;
  const int refused = keepout_law_init_ftsmc(&laws[0], &bad, &cones, error, sizeof error);
  init |= keepout_law_init_ftsmc(&laws[0], &f, &cones, error, sizeof error);
  const std::uint64_t n1 = g_allocations;
  for (int n = 0; n < kN; ++n) {  // no gtest macro in here: they allocate
    const keepout_state x = toC(in[n].x);
    const keepout_reference ref = toC(in[n].ref);
    const double z[3] = {in[n].z[0], in[n].z[1], in[n].z[2]};
    double z_dot[3];
    keepout_output out;
    keepout_safety_step step;
    (void)keepout_law_set_internal_state(&laws[1], z);
    (void)keepout_law_internal_state_rate(&laws[1], &x, z, &ref, in[n].t, z_dot);
    for (int l = 0; l < 3; ++l) {
      status[3 * n + l] = keepout_law_update(&laws[l], &x, &ref, in[n].t, &out);
      (void)keepout_safety_filter_apply(&filter, &x, out.tau_B, 0.0, &step);
    }
  }
  const std::uint64_t n2 = g_allocations;
  EXPECT_EQ(init, KEEPOUT_OK);
  EXPECT_EQ(refused, KEEPOUT_INVALID_ARGUMENT);
  EXPECT_EQ(n1 - n0, 0u) << "allocations in the C interface's init functions";
  EXPECT_EQ(n2 - n1, 0u) << "allocations in " << kN << " steps of three laws and the filter";
  EXPECT_EQ(std::count(status.begin(), status.end(), KEEPOUT_OK), 3 * kN) << "every update ran its full path";
}
