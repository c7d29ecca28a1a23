#pragma once
// Every numerical threshold of keepout, with the reason for its value.
// Nothing else in the library hard-codes a tolerance.

namespace keepout::tol {

// --- SO(3) Taylor branches (one threshold per quantity) -------------------
// exp, log and dexpInvRight switch to their series below this rotation
// angle [rad]. Each series is kept to theta^6, so its truncation error at
// 1e-2 is below 3e-21 relative (the next terms are theta^8/362880 for exp,
// 127 theta^8/1209600 for log, theta^8/47900160 for dexpInvRight), far below
// double epsilon. The closed forms carry cancellation of order
// eps/theta^2 ~ 2e-12 there. 1e-2 is also where the integrator's rotation
// vectors lie (h |omega| at 100 Hz and 1 kHz), so a step takes no sin or
// cos for them (docs/performance.md).
inline constexpr double kSmallAngle = 1e-2;

// so3::rightJacobianRate switches to its series below this angle [rad]: its
// coefficients a_th/th = (th sin th - 2(1 - cos th))/th^4 and
// b_th/th = ((1 - cos th) th - 3(th - sin th))/th^5 cancel as eps/th^4 and
// eps/th^5 in closed form (1e-13 relative at 0.1, but 1e-6 at kSmallAngle),
// while their series to th^6 are exact to 1e-17 relative at 0.1.
inline constexpr double kJacobianRateSeriesAngle = 0.1;

// log(R) near pi: when 1 + cos(theta) falls below this, the axis is taken from
// the symmetric part (R + R^T)/2 = c I + (1-c) u u^T instead of (R - R^T)^vee,
// whose norm 2 sin(theta) has lost all relative precision.
inline constexpr double kNearPiCos = 1e-6;

// --- Admissibility ---------------------------------------------------------
// Antipode guard: s^2 = 1 + tr(R_e) (computed stably, see potential.hpp)
// must exceed this for R_e to be in the domain of e_r. s^2 = 1e-24 is a
// rotation angle of pi - 1e-12 rad: closer than that, (R - R^T)^vee is pure
// rounding noise and the direction of e_r is undefined in double precision.
inline constexpr double kMinS2 = 1e-24;

// Cone boundary guard for the barrier: the law needs m_i = cos(theta_i) -
// y_i^T R_e g > kMinMargin. m_i is a difference of O(1) numbers, so values
// below ~1e-15 are rounding noise; 1e-14 keeps ~1 significant digit of m_i
// and lets states at 1e-9 from a cone (m ~ 1e-9) be evaluated.
inline constexpr double kMinMargin = 1e-14;

// Scenario validation: an initial/desired attitude "on the boundary" of a
// cone is one with m_i <= this [cos units]. It is larger than kMinMargin so
// that a file's attitude that rounds onto the boundary is rejected rather
// than started with a barrier of ~1e14.
inline constexpr double kBoundaryMargin = 1e-12;

// Scenario validation: tr(R_e(0)) = -1 is rejected when s^2 <= this
// (rotation angle within ~1e-6 rad of pi).
inline constexpr double kAntipodeInput = 1e-12;

// --- Input checks ------------------------------------------------------------
// A `matrix` attitude is accepted as a rotation when ||R^T R - I||_F and
// |det R - 1| are below this (then projected onto SO(3)). 1e-6 admits
// matrices printed with ~7 significant digits.
inline constexpr double kRotationInput = 1e-6;

// Non-unit axis/boresight/quaternion: normalised with a warning when
// | ||x|| - 1 | exceeds this.
inline constexpr double kUnitNorm = 1e-9;

// Inertia symmetry: |I - I^T|_max <= this * |I|_max.
inline constexpr double kInertiaSymmetry = 1e-9;

// duration must be an integer number of control periods to this relative
// tolerance, so that the final time is exactly duration.
inline constexpr double kStepCount = 1e-9;

// --- Reference trajectories -------------------------------------------------
// A [[desired.segment]] must start with the rate the previous one ends with,
// to this absolute tolerance [rad/s]: rates are given with ~7 digits, and a
// real jump is a discontinuity of omega_d the law cannot follow.
inline constexpr double kRateJump = 1e-9;

// A profile's given omega must agree with the rate its attitudes imply to
// this fraction of the profile's peak rate: the implied rate is a
// second-order estimate, off by about (2 pi h / P)^2 / 3 of the peak for a
// motion of period P sampled every h, under 10 % down to 6 rows a period;
// rates in another frame or in deg/s are off by far more. The peak is at
// least kProfileRateFloor [rad/s], so that a profile at rest is not judged
// on its rounding.
inline constexpr double kProfileRateMismatch = 0.1;
inline constexpr double kProfileRateFloor = 1e-6;

// Reference validation: an angular margin of R_d(t) at or below this counts
// as touching the cone [rad]. The march steps by (margin - this)/max rate,
// so the margin is known to stay above it between samples; this is also the
// smallest step, near a cone.
inline constexpr double kReferenceStepAngle = 1e-5;

// --- Safety filter ------------------------------------------------------------
// The great-circle normal n = (g x y)/sin(phi) of a cone (docs/safety.md, S1)
// is formed only when sin(phi) exceeds this. g x y is a difference of O(1)
// products, so below it n would carry relative rounding error above ~1e-7;
// there the boresight is within 1e-9 rad of the axis or of its antipode, and
// the filter takes the boresight's whole speed as the closing speed instead.
inline constexpr double kSafetyAxisSin = 1e-9;

// The filter forms cheap lower bounds of H_i and of a cone's row term, and
// skips the exact value (its asin or acos) while the bound clears the
// decision. Each bound is lowered by this much relative to the magnitudes it
// is made of, plus kSafetyFloor: the expressions compared round by a few ulp
// (~1e-15 relative), so 1e-12 keeps every bound below the value it stands
// for with three orders to spare, and the decisions are those of the exact
// values.
// kSafetyFloor keeps the slack positive when every magnitude is 0.
inline constexpr double kSafetySlack = 1e-12;
inline constexpr double kSafetyFloor = 1e-300;

// sin and cos of S3's braking distance L (S9's hi = phi + L) are taken from
// their series to L^13 and L^14 below this [rad]: the first terms left out,
// L^15/15! and L^16/16!, are below 3e-21 of the values there, so the series
// round like sincos itself (test: SafetyFilter.BrakingAngleSeriesRoundsLikeSinAndCos).
inline constexpr double kSafetySeriesAngle = 0.25;
// The backup filter (S10): below this sin(angle) between the boresight and
// a cone's axis the angle's derivatives use it instead (the boresight on the
// axis, deep inside the cone, where the rows' direction does not matter).
inline constexpr double kBackupAxisSin = 1e-9;
// The harbour check at load (S10, "The harbour check"): the samples are dt
// apart with L dt / 2 at most this [rad] (0.06 deg: dt = 1.8 s at the LEO
// Earth's 1.1e-3 rad/s), and no closer than kHarbourMinStep [s] (a cone
// turning fast is then charged more, never sampled more).
inline constexpr double kHarbourSampleCharge = 1e-3;
inline constexpr double kHarbourMinStep = 0.01;
// The clearance a harbour keeps beyond Phi_T, the buffer and the
// prediction's charge [rad] (0.5 deg): room for the backup's RK4 and its
// Hermite minimum, which are not charged (S10, "Remaining assumptions").
inline constexpr double kHarbourMargin = 0.5 * 3.14159265358979323846 / 180.0;
// The sky's interpolation error the simulator's cones carry (docs/sky.md: below 1e-6 rad).
inline constexpr double kSkyInterpolation = 1e-6;

// The filter's exact box QP (S7) accepts a free component as stationary
// when its gradient is below this times the magnitudes it is the
// difference of: ~1e4 ulp, above the rounding of one 3x3 product and solve.
inline constexpr double kBoxStationarity = 1e-12;

// The filter's projection onto the box and the cones' rows (S9) accepts a
// constraint violated by at most this distance [N*m]: ~1e4 ulp of an O(1)
// torque, above the rounding of the active set's QR. A row met only to this
// changes its barrier's rate by 1e-12 |a| [rad/s], far below its margin nu.
inline constexpr double kSafetyProjection = 1e-12;

// S5's second torque bound N is the first answer's norm times this (S9, "The
// hold margin"). The rows built for the larger N are tighter and move the
// answer a little further out; with 5 % headroom it stays within the bound
// and the second pass holds, so the third (at the box's largest torque |U|,
// valid for any torque but the most conservative) is rare: none of the
// 19 728 active steps of the filtered Example 1 and Example 2 at 1 N*m took
// it, and 479 took the second (docs/safety.md, "The bounds of the filter's
// loops").
inline constexpr double kSafetyBoundHeadroom = 1.05;

// The box-and-rows projection (box_rows_qp.hpp) takes a constraint's normal
// as dependent on the active ones when the part of it orthogonal to them has
// squared norm below this many machine epsilons: the normals are unit, so
// an independent one leaves at least sin^2 of its angle to their span, and
// what rounding leaves of a dependent one is a few eps^2, far below 64 eps.
inline constexpr double kBoxRowsQpDependence = 64.0;

// --- Reaction wheels -----------------------------------------------------------
// The working wheels' axes must span R^3: the smallest eigenvalue of G G^T
// (axes unit) must exceed this. At 1e-6 the weakest body direction needs
// wheel torques 1e3 times the torque asked for (sigma_min = 1e-3), past
// which an allocation is rounding-dominated; a layout that close to planar
// is a mistake in the file, not a design.
inline constexpr double kWheelSpan = 1e-6;

// A null-vector component below this [-] (the null vector is unit) counts
// as zero in the allocation's exact search: that wheel then bounds the
// body-torque scale s directly instead of the null coordinate z, which
// avoids dividing a limit by rounding noise.
inline constexpr double kWheelNullComponent = 1e-12;

// --- Gravity gradient -----------------------------------------------------------
// The orbit normal must be perpendicular to the nadir to this cosine; the
// loader then removes the residual component. 1e-6 admits directions
// printed with ~7 significant digits, as for kRotationInput.
inline constexpr double kOrbitNormal = 1e-6;

// --- The disturbance along a run (DisturbanceSampler::next) --------------------
// A step's sinusoids are the last step's turned by the step's angle: each
// turn rounds the sine and cosine by ~1 ulp, so after n turns they are within
// ~2 n ulp of the direct sincos. Every 64 steps they are taken from t again,
// which keeps the model's torque within 64 * 2 * 1.1e-16 = 1.4e-14 of its
// amplitude, while a step's sincos (about 5 % of a 1 kHz step) is paid once
// per 64 steps.
inline constexpr int kDisturbanceAnchorSteps = 64;

// --- Derivative evaluation near e_r = 0 --------------------------------------
// Below this ||e_r||, the unit vector e_r/||e_r|| is not formed: the
// rank-one terms of D_p, of the q-term derivative and of rho_dot are
// multiplied by ||e_r|| (or a higher power) and vanish to double precision.
inline constexpr double kTinyNorm = 1e-300;

// The barrier sum takes one logarithm of the product of the margins
// (potential.hpp). The product is folded into the sum of logarithms when it
// falls below this, before the next factor: a factor is above kMinMargin
// (1e-14) and at most 2, so the product stays in [1e-304, 2^16], inside
// double's normal range (2.2e-308). With 16 cones it is never folded unless
// margins are below ~1e-18 on average, which the guard forbids.
inline constexpr double kLogProductFloor = 1e-290;

// --- The sky (docs/sky.md) ------------------------------------------------------
// Kepler's equation (sky/kepler.hpp) takes E - sin E from its Taylor series
// below this eccentric anomaly [rad]: to E^19/19! the series is exact to
// 1e-19 of its sum there, while the subtraction E - sin E would lose all
// relative precision as E -> 0 (it is ~E^3/6), and with it the residual of
// an orbit near e = 1 at perigee. Above it E - sin E >= 0.158 and the
// subtraction loses under 3 bits.
inline constexpr double kKeplerSeriesAngle = 1.0;

// Newton steps of Kepler's equation at most. The start is within a factor 2
// of the root and the iterates decrease monotonically (sky/kepler.hpp); the
// most any (e, M) takes, over a grid of e up to 1 - 1e-9 and M down to
// 1e-300, is 8, the last of which only confirms the root (test:
// SkyKepler.MachinePrecisionOverEveryEccentricity), so 12 is never reached:
// it only bounds the loop.
inline constexpr int kKeplerMaxIterations = 12;

// A j2 orbit from a state (sky/orbit.hpp) refits its ellipse until the
// model's velocity at t = 0 matches the given one to this fraction of |v|
// [-], a few ulp: each pass shrinks the mismatch by ~1e-3 (J2 (R_E/p)^2),
// from ~1e-4 of |v|, so 4 passes reach it and kOrbitStatePasses only bounds
// the loop (test: SkyOrbit.FromStateReturnsTheStateUnderJ2).
inline constexpr double kOrbitStateMatch = 1e-15;
inline constexpr int kOrbitStatePasses = 8;

// --- The control path in float (docs/precision.md) ---------------------------
// The control path is templated on its scalar T. Its guards and thresholds are
// read through Precision<T>: for double they are the constants above, bit for
// bit; for float (unit roundoff u = 6e-8, against 1.1e-16) each is moved to
// where it keeps the same meaning in float arithmetic.
template <typename T>
struct Precision;

template <>
struct Precision<double> {
  static constexpr double kMinS2 = tol::kMinS2;
  static constexpr double kMinMargin = tol::kMinMargin;
  static constexpr double kTinyNorm = tol::kTinyNorm;
  static constexpr double kSafetyAxisSin = tol::kSafetyAxisSin;
  static constexpr double kSafetySlack = tol::kSafetySlack;
  static constexpr double kSafetyFloor = tol::kSafetyFloor;
  static constexpr double kBoxStationarity = tol::kBoxStationarity;
  static constexpr double kSafetyProjection = tol::kSafetyProjection;
  static constexpr double kLogProductFloor = tol::kLogProductFloor;
};

template <>
struct Precision<float> {
  // s^2 = 1 + tr R_e at an angle pi - delta is ~delta^2, and v = (R_e - R_e^T)^vee
  // is ~2 delta u carrying ~1e-7 of rounding. At s^2 = 1e-8 (delta = 1e-4 rad)
  // the direction of e_r is still known to ~5e-4; closer, it is noise.
  static constexpr float kMinS2 = 1e-8f;
  // m_i = cos(theta_i) - y_i . R_e g is a difference of O(1) floats, ~2e-7 of
  // rounding: 1e-6 keeps about one significant digit, as 1e-14 does in double.
  static constexpr float kMinMargin = 1e-6f;
  // e_r/|e_r| is not formed below this; |e|^(p-1) at 1e-30 is ~1e12, still
  // far from float's overflow (3e38), and 1e-30 is above its normal range's
  // bottom (1.2e-38).
  static constexpr float kTinyNorm = 1e-30f;
  // g x y carries ~1e-7 of rounding: above sin(phi) = 1e-4 the cone's normal
  // is known to ~1e-3, the filter's only use of it.
  static constexpr float kSafetyAxisSin = 1e-4f;
  // The filter's bounds round by a few float ulp (~3e-7 relative): 1e-5
  // keeps them below their values with the same margin as 1e-12 in double.
  // The floor is above float's normal range's bottom (1.2e-38).
  static constexpr float kSafetySlack = 1e-5f;
  static constexpr float kSafetyFloor = 1e-30f;
  // ~1e3 float ulp: above the rounding of one 3x3 product and solve.
  static constexpr float kBoxStationarity = 1e-4f;
  // ~1e3 float ulp of an O(1) torque, as 1e-12 is in double.
  static constexpr float kSafetyProjection = 1e-4f;
  // A factor of the margins' product is above kMinMargin (1e-6): folding the
  // product below 1e-30 keeps it above 1e-36, inside float's normal range
  // (1.2e-38). Six cones at 1e-6 fold once.
  static constexpr float kLogProductFloor = 1e-30f;
};

}  // namespace keepout::tol
