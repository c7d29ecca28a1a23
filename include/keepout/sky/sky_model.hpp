#pragma once
// The sky at the control rate (docs/sky.md, "The per-step model"): given t,
// every body's direction from the spacecraft with its first two time
// derivatives, the Earth's limb radius with its two derivatives, and the
// spacecraft's r, v, a in N.
//
// Evaluated directly, the sky costs ~157 us (ERFA) plus ~0.3 us (the
// analytic orbit), and from interpolated positions ~80 ns (three
// normalisations and their derivatives): all over the per-step budget of
// 40 ns. So it is built in two levels of knots, on fixed grids anchored at
// t = 0 (docs/theory.md, SK9):
//   ephemeris knots, every ephemeris_knot_s: the geocentric Sun and Moon
//     from ERFA (r, v), joined by cubic Hermite interpolants;
//   sky knots, every knot_s (ephemeris_knot_s is a whole multiple of it, so
//     that no sky segment straddles an ephemeris knot): the exact sky of
//     those interpolants and of the analytic orbit (each direction and its
//     two derivatives, the limb's sine and its two; sky/bodies.hpp), joined
//     by one quintic Hermite interpolant of them stacked in one vector
//     (SkyStack).
// A step evaluates that one quintic (three Horner sums over the stacked
// vector, in packed SIMD) and the limb radius from its sine. docs/sky.md
// gives the measured error against direct evaluation (SkyModel::exact):
// below 1e-9 rad everywhere in the domain, 1e-12 in LEO. The interpolated
// directions are unit to that error, not exactly.
//
// The knot cache. update(t) keeps the segment that holds t; when t leaves
// it, the next segment is fitted (one new knot: the last one is reused when
// t moves to the following segment, two otherwise). A segment is a pure
// function of its index, so the state at t never depends on the times asked
// before: any order, any history, gives bit-identical results. Moving
// forward costs one sky knot per knot_s (~0.5 us) and one ephemeris knot
// per ephemeris_knot_s (~60 us): well under 1 ns per 100 Hz step, amortised.
// Going back, or jumping, refits the segments of t (up to ~130 us). A
// consumer whose times run their own way (a prediction over a horizon) holds
// its own copy: copies share nothing. Nothing here allocates.

#include <cstdint>
#include <limits>
#include <optional>

#include <Eigen/Core>

#include "keepout/result.hpp"
#include "keepout/sky/bodies.hpp"
#include "keepout/sky/epoch.hpp"
#include "keepout/sky/ephemeris.hpp"
#include "keepout/sky/hermite.hpp"
#include "keepout/sky/orbit.hpp"

namespace keepout::sky {

/// The knot spacings. The defaults are what docs/sky.md measures.
struct SkyOptions {
  double ephemeris_knot_s = 600.0;  // ERFA's Sun and Moon [s], in [1, 3600], a whole multiple of knot_s
  double knot_s = 30.0;             // the per-step interpolant [s], in [1, 60]
};

/// |t| at most this [s] (about 100 years): past it no epoch of 1900-2099
/// stays inside the ephemerides' range, and the knot index stays an exact
/// integer in double.
inline constexpr double kMaxSkyTime_s = 3.2e9;

/// The sky as one stacked vector, the per-step interpolant's: the Sun's,
/// the Moon's and the Earth's unit directions [-] and the sine of the
/// Earth's limb radius, x = R_E/|r| [-]: ten numbers, five SIMD packets. Its
/// first and second time derivatives stack the rates in the same places.
/// The limb enters as its sine, not as the radius: asin(R_E/|r|) has a
/// square-root cusp at the surface that a polynomial follows badly near a
/// low perigee (1000 times worse at 30 s knots), while R_E/|r| is smooth.
/// The spacecraft's r is -(R_E/x) times the Earth's direction.
using SkyStack = Eigen::Matrix<double, 10, 1>;
inline constexpr int kStackDirection[kBodyCount] = {0, 3, 6};  // by Body
inline constexpr int kStackLimbSine = 9;

/// The sky at one time. The per-step call writes the stacked jet and the
/// limb, nothing else; the accessors unpack the jet on demand.
struct SkyState {
  double t_s = 0;           // [s] from the epoch
  bool has_orbit = false;   // false: the spacecraft sits at the geocentre, no Earth
  Jet<SkyStack> jet;        // the stacked sky and its two time derivatives
  LimbRadius limb;          // the Earth's limb radius (zero without an orbit)

  /// The body's direction from the spacecraft (the Earth's is zero without an orbit).
  Direction body(Body b) const {
    const int at = kStackDirection[static_cast<int>(b)];
    return Direction{jet.x.segment<3>(at), jet.dx.segment<3>(at), jet.ddx.segment<3>(at)};
  }
  /// The Earth's limb radius and its rates (zero without an orbit).
  const LimbRadius& earthLimb() const { return limb; }
  /// r, v, a of the spacecraft in N (zero without an orbit), from the
  /// Earth's direction u and the limb's sine x: r = -|r| u with
  /// |r| = R_E/x, and its two derivatives by the product rule.
  OrbitState spacecraft() const;
};

class SkyModel {
 public:
  /// Domain: options as SkyOptions states. Without an orbit the spacecraft
  /// is at the geocentre: the Sun and the Moon are geocentric and there is
  /// no Earth (has_orbit is false).
  static Result<SkyModel> create(const Epoch& epoch, const std::optional<Orbit>& orbit,
                                 const SkyOptions& options = {});

  /// The sky at t, interpolated; state() holds it. Domain: t finite,
  /// |t| <= kMaxSkyTime_s; refused otherwise (the state is then unchanged).
  Status update(double t_s);
  const SkyState& state() const { return state_; }

  /// The sky at t evaluated directly: ERFA and the analytic orbit, no
  /// interpolation (the body's acceleration, which ERFA does not give, is
  /// the central difference of its velocity over +-kBodyAccelerationStep_s).
  /// The reference the interpolation is measured against. Domain: as update.
  Result<SkyState> exact(double t_s) const;

  const Epoch& epoch() const { return epoch_; }
  const std::optional<Orbit>& orbit() const { return orbit_; }
  const SkyOptions& options() const { return options_; }

  /// exact()'s difference step for the bodies' acceleration [s]: its error
  /// is dt^2/6 |d^4r/dt^4|, 1e-14 km/s^2 for the Moon (1e-8 of its size).
  static constexpr double kBodyAccelerationStep_s = 60.0;

 private:
  SkyModel(const Epoch& epoch, const std::optional<Orbit>& orbit, const SkyOptions& options)
      : epoch_(epoch), orbit_(orbit), options_(options) {}

  struct EphemerisKnot {
    BodyPositionVelocity sun, moon;
  };
  EphemerisKnot ephemerisKnot(std::int64_t k) const;
  void fitEphemeris(std::int64_t k);
  Jet<SkyStack> skyKnot(std::int64_t k);
  void fitSky(std::int64_t k);

  Epoch epoch_;
  std::optional<Orbit> orbit_;
  SkyOptions options_;

  // The caches: the segments that hold the last t, and their right knots.
  // Sky segment k holds exactly the t with k knot_s <= t < (k+1) knot_s, in
  // the products as written (sky_t0_, sky_t1_), whether found by the cache's
  // test or by segmentOf: so the segment, and the state, depend on t alone.
  static constexpr std::int64_t kNoSegment = std::numeric_limits<std::int64_t>::min();
  std::int64_t segmentOf(double t) const;
  std::int64_t ephemeris_k_ = kNoSegment;
  std::int64_t sky_k_ = kNoSegment;
  double sky_t0_ = 1.0, sky_t1_ = 0.0;  // [s]; empty until the first fit
  EphemerisKnot ephemeris_right_;
  Jet<SkyStack> sky_right_;
  CubicHermite<Vec3> sun_, moon_;
  QuinticHermite<SkyStack> sky_;
  SkyState state_;
};

}  // namespace keepout::sky
