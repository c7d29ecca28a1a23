#pragma once
// The sizes keepout refuses at load, each with its reason (docs/scenario.md,
// "Limits"). They bound the work and the memory of one command, so that a
// mistyped value is refused in milliseconds (exit 2) rather than hanging or
// dying in the middle of a run. The last section holds the bounds of the
// control path's loops (docs/safety.md, "The bounds of the filter's loops").
// tolerances.hpp holds the numerical thresholds; these are sizes and counts.

#include <cstddef>

namespace keepout::limits {

// A scenario is a few kB of TOML. The loader reads at most this many bytes,
// so that a wrong path (a device, a log) is refused instead of filling the
// memory [bytes].
inline constexpr std::size_t kMaxScenarioBytes = 16u << 20;

// Integrator steps of one run, (duration / control_period) * substeps.
// keepout does about 2e6 control steps per second, so 1e9 is ten minutes
// to an hour of one core: a month at 100 Hz, or a year at 10 Hz in pieces.
// Beyond it the run is almost surely a typo (duration = 1e20).
inline constexpr double kMaxIntegratorSteps = 1e9;

// Rows of a kept trajectory, (control steps / output_every) + 2. A row is
// about 600 bytes in memory and 300 to 900 in trajectory.csv, so 2e6 rows
// are about 1.2 GB of memory: 2000 s at 1 kHz with output_every = 1.
inline constexpr double kMaxTrajectoryRows = 2e6;

// The reference may turn at most this angle per control period [rad]
// (max |omega_d| * control_period). A sampled-data law holds its torque for
// a period; a reference that turns more than half a radian between two
// samples is not tracked but aliased (at pi per period it looks static).
inline constexpr double kMaxReferenceTurnPerPeriod = 0.5;

// A turning constraint axis (axis_rate) may turn at most this angle over a
// run [rad], about 16 000 turns (a LEO orbit's Earth direction for 2.9
// years): the loader's march over the run takes a step per margin's worth
// of turn, so the total turn bounds its time (about 0.1 s here).
inline constexpr double kMaxAxisTurn = 1e5;

// A reference profile ([desired] model = "table") has at most this many
// rows, and its file at most kMaxProfileBytes: a day at 10 Hz is 864 000
// rows. Each row becomes a segment of about 250 bytes, so the limit bounds
// the memory at about 250 MB and the load at about a second.
inline constexpr std::size_t kMaxProfileRows = 1'000'000;
inline constexpr std::size_t kMaxProfileBytes = 128u << 20;

// A profile's rows are at least kMinProfileRowSpacing apart and at most
// kMaxProfileTime from the start [s]: a profile samples an attitude motion,
// at most at a MHz, over at most 30 years. Within both, the interpolant's
// coefficients (T omega, T^2 domega/dt) and the rows' estimated rates
// (angles over spacings, squared) stay finite.
inline constexpr double kMinProfileRowSpacing = 1e-6;
inline constexpr double kMaxProfileTime = 1e9;

// Two consecutive rows of a profile may differ by at most this rotation
// [rad], a quarter turn. The interpolant joins them in the chart
// log(R_k^T R_k+1), which is ambiguous at pi; and rows a quarter turn
// apart no longer say which way the attitude went between them.
inline constexpr double kMaxProfileRowTurn = 1.5707963267948966;

// The smallest keep-out cone half-angle [deg]: 3.6 arcsec, finer than any
// attitude knowledge. Its cosine is 1 - 1.5e-10, still resolved; below
// about 1e-6 deg the cosine rounds to 1 and the cone is empty in double
// precision.
inline constexpr double kMinHalfAngleDeg = 1e-3;

// sampledBound() evaluates the disturbance at most this many times (about
// 0.1 s); beyond it the check compares against the model's analytic bound
// instead, an upper bound of the sampled peak.
inline constexpr double kMaxBoundSamples = 4e6;

// A computation delay ([timing] delay_steps) is at most this many control
// periods: the commands in flight are a fixed ring of this size (no
// allocation in the step loop), and 64 periods is 0.64 s at 100 Hz, past
// any flight computer's latency.
inline constexpr int kMaxDelaySteps = 64;

// A campaign's summary.json lists the reasons of its error runs, one entry
// per distinct detail, at most this many (in order of their first run); the
// rest are counted in errors_unlisted. Most campaigns fail for one or two
// reasons; a detail that names a run (a number in it) would otherwise make
// the summary grow with the runs. runs.csv keeps every detail.
inline constexpr std::size_t kMaxSummaryErrorDetails = 20;
// The runs of one campaign (montecarlo --runs, sweep --runs times its grid
// points): a campaign holds a row per run in memory (an McRow is 784 bytes
// on x86-64, so 3.9 GB at the limit), and a larger count is refused before
// anything is allocated, not found by bad_alloc. A longer campaign runs in
// slices (the Python API's run ranges, docs/python.md).
inline constexpr long kMaxCampaignRuns = 5'000'000;
// The points of a sweep's grid: each holds its loaded problem (7.7 kB
// before its tables), so 0.8 GB at the limit, loaded before the first run.
inline constexpr long kMaxSweepPoints = 100'000;
// Worker threads of a campaign: more than a run each cannot help, nor more
// than any machine this is run on has cores; a larger --threads is capped.
inline constexpr int kMaxThreads = 1024;
// --- The bounds of the control path's loops -----------------------------------
// Every loop of the control layer runs at most a number of times fixed at
// compile time: over the three body axes, over a cone set (at most kMaxCones,
// constraints/cone.hpp, by the capacity of its array), or up to one of the
// counts below. A loop that reaches its count without its answer reports
// that, and the filter then brakes (docs/safety.md, S7); none loops on.
// tests/test_safety_worst_case.cpp drives the filter through the worst
// states a search finds and checks each count.

// S5's hold bound w_up starts at |omega_k| + 2 T wdot(|omega_k|) and is
// iterated, w_up <- |omega_k| + 2 T wdot(w_up), until w_up >= |omega_k| +
// T wdot(w_up) proves it. An iteration goes on only while T wdot(w_up) >
// w_up - |omega_k|, and the next excess w_up - |omega_k| is 2 T wdot(w_up):
// every further iteration more than doubles the excess. Where the update
// has a fixed point w*, the excess never passes w* - |omega_k|, so 8
// iterations prove the bound unless wdot grows more than 2^9-fold between
// |omega_k| and w*. Where no iterate proves it, S5 bounds no rate over the
// period, and the filter brakes (S7). For Example 2's body at T = 0.01 s
// the bound holds with no iteration below |omega| = 69 rad/s, with one up
// to 83 rad/s, and not beyond (the worst-case search finds no more): 8 is
// the loop's cap, far above its need.
inline constexpr int kSafetyHoldIterations = 8;

// S5's torque bounds N for the rows (docs/safety.md, S9 "The hold margin"):
// |clamp(tau_nom)|, then the answer's norm with tol::kSafetyBoundHeadroom,
// then |U|, the box's largest torque. |U| bounds every torque in the box, so
// the third answer is always kept: at most three builds of the rows and
// three solves of the box-and-rows problem per step.
inline constexpr int kSafetyHoldPasses = 3;

// Rows of one cone (S9, "The hold margin"): delta's, H_0's and H_c's on S9's
// pieces, or S3's alone. The filter's problem has at most
// kSafetyRowsPerCone * kMaxCones rows.
inline constexpr int kSafetyRowsPerCone = 3;

// The box |u_k| <= U_k has two faces per axis: the box-and-rows problem's
// first six constraints, and the six kinks of its one-row closed form.
inline constexpr int kBoxFaces = 6;

// The exact minimiser over the box (S7) tries each component free, at -U_k
// or at +U_k: 3^3 patterns.
inline constexpr int kBoxPatterns = 27;

// The box-and-rows projection (box_rows_qp.hpp, Goldfarb and Idnani's dual
// active-set method) adds one violated constraint per outer step. The method
// ends in finitely many: each full step raises the objective, so no active
// set recurs; but that count, all active sets of at most three of the
// 6 + 48 constraints, is 26 290. The solver stops after this many additions
// per constraint instead (216 with 48 rows, 28 with one): far above the
// worst case the search finds (tests/test_safety_worst_case.cpp), and when
// reached the problem is reported infeasible, which the filter answers with
// S7's braking.
inline constexpr int kBoxRowsQpAdditionsPerConstraint = 4;

// Between two additions the projection drops at most three constraints: at
// most three are active in R^3, each partial step drops one, and with none
// active the step is full. So one addition takes at most 3 + 1 steps.
inline constexpr int kBoxRowsQpStepsPerAddition = 4;

// The backup filter on moving cones (docs/safety.md, S10).
// Harbours of one filter: the sky offers +-n and a few more; two are the
// design's choice, four leave room for a scenario's own.
inline constexpr int kMaxHarbours = 4;
// RK4 steps of one backup trajectory, horizon / step: 240 s at 4 s is 60;
// 256 allows a 1 s step over four minutes, and bounds the step's work.
inline constexpr int kBackupMaxSteps = 256;
// Directions (w, s) = r (cos a, sin a), a in [0, pi/2], on which make()
// checks that V decreases on the boundary of S (S10): 512 resolve the
// bound's trigonometric polynomials, whose period is pi, far finer than
// their features.
inline constexpr int kBackupTerminalGrid = 512;
// Candidate weights eps of V's cross term, fractions of its largest
// admissible value: the best of 16 is within a few per cent of the optimum.
inline constexpr int kBackupEpsCandidates = 16;
// Samples of checkHarbour over a run: a day at 0.1 s, or a year at 30 s;
// the caller chooses dt with the Lipschitz bound.
inline constexpr int kMaxHarbourSamples = 1'000'000;
// The Fibonacci grid of harbour candidates the sim checks at load: 256
// directions are 12.7 deg apart (4 pi / 256 sr each), finer than the cones.
inline constexpr int kHarbourGrid = 256;

}  // namespace keepout::limits
