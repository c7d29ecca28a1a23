// The per-step sky (include/keepout/sky/sky_model.hpp).

#include "keepout/sky/sky_model.hpp"

#include <cmath>

namespace keepout::sky {
namespace {

constexpr Error kBadEphemerisKnot{ErrorCode::InvalidArgument,
                                  "ephemeris_knot_s must be in [1, 3600] s and a whole multiple of knot_s"};
constexpr Error kBadKnot{ErrorCode::InvalidArgument, "knot_s must be in [1, 60] s"};
constexpr Error kBadSkyTime{ErrorCode::InvalidArgument,
                         "t must be finite and at most 3.2e9 s (100 years) from the epoch"};

bool timeInDomain(double t) { return std::isfinite(t) && std::fabs(t) <= kMaxSkyTime_s; }

// The exact sky (SK7, SK8), stacked, from the spacecraft's jet (null
// without an orbit) and the bodies' geocentric jets.
void assemble(SkyState& s, double t, const Jet<Vec3>* sc, const Jet<Vec3>& sun, const Jet<Vec3>& moon) {
  s = SkyState{};
  s.t_s = t;
  auto put = [&](int at, const Direction& d) {
    s.jet.x.segment<3>(at) = d.u_N;
    s.jet.dx.segment<3>(at) = d.du_N;
    s.jet.ddx.segment<3>(at) = d.ddu_N;
  };
  const Jet<Vec3> here = sc ? *sc : Jet<Vec3>{};
  put(kStackDirection[static_cast<int>(Body::Sun)],
      directionOf(sun.x - here.x, sun.dx - here.dx, sun.ddx - here.ddx));
  put(kStackDirection[static_cast<int>(Body::Moon)],
      directionOf(moon.x - here.x, moon.dx - here.dx, moon.ddx - here.ddx));
  if (!sc) return;
  s.has_orbit = true;
  // The Earth is seen along s = -r; its range is |r|, shared with the limb.
  const Range earth = rangeOf(here.x, here.dx, here.ddx);
  put(kStackDirection[static_cast<int>(Body::Earth)], directionOf(-here.x, -here.dx, -here.ddx, earth));
  s.limb = earthLimb(earth);
  // The limb's sine x = R_E/|r| and its rates (SK7's x, x_dot, x_ddot).
  const double x = kEarthRadius * earth.inv_rho;
  s.jet.x(kStackLimbSine) = x;
  s.jet.dx(kStackLimbSine) = -earth.alpha * x;
  s.jet.ddx(kStackLimbSine) = (2.0 * earth.alpha * earth.alpha - earth.beta) * x;
}

Jet<Vec3> jetOf(const OrbitState& o) { return Jet<Vec3>{o.r_N_km, o.v_N_km_s, o.a_N_km_s2}; }

}  // namespace

OrbitState SkyState::spacecraft() const {
  if (!has_orbit) return OrbitState{};
  const Direction e = body(Body::Earth);
  const double x = jet.x(kStackLimbSine), x_dot = jet.dx(kStackLimbSine), x_ddot = jet.ddx(kStackLimbSine);
  const double inv_x = 1.0 / x;
  const double rho = kEarthRadius * inv_x;                                                  // |r| [km]
  const double rho_dot = -rho * x_dot * inv_x;                                              // [km/s]
  const double rho_ddot = rho * (2.0 * x_dot * x_dot * inv_x - x_ddot) * inv_x;             // [km/s^2]
  return OrbitState{-rho * e.u_N, -(rho_dot * e.u_N + rho * e.du_N),
                    -(rho_ddot * e.u_N + 2.0 * rho_dot * e.du_N + rho * e.ddu_N)};
}

Result<SkyModel> SkyModel::create(const Epoch& epoch, const std::optional<Orbit>& orbit, const SkyOptions& options) {
  if (!(options.knot_s >= 1.0 && options.knot_s <= 60.0)) return kBadKnot;
  const double ratio = options.ephemeris_knot_s / options.knot_s;
  if (!(options.ephemeris_knot_s >= 1.0 && options.ephemeris_knot_s <= 3600.0) ||
      !(std::fabs(ratio - std::round(ratio)) <= 1e-9 * ratio))
    return kBadEphemerisKnot;
  return SkyModel(epoch, orbit, options);
}

SkyModel::EphemerisKnot SkyModel::ephemerisKnot(std::int64_t k) const {
  const double t = static_cast<double>(k) * options_.ephemeris_knot_s;
  return EphemerisKnot{sunGeocentric(epoch_.tdb(t)), moonGeocentric(epoch_.tt(t))};
}

void SkyModel::fitEphemeris(std::int64_t k) {
  const double h = options_.ephemeris_knot_s;
  // Moving on to the next segment: its left knot is the old right one.
  const EphemerisKnot left = (k == ephemeris_k_ + 1 && ephemeris_k_ != kNoSegment) ? ephemeris_right_ : ephemerisKnot(k);
  ephemeris_right_ = ephemerisKnot(k + 1);
  const double t0 = static_cast<double>(k) * h;
  const EphemerisKnot& right = ephemeris_right_;
  sun_ = CubicHermite<Vec3>::fit(t0, h, left.sun.r_N_km, left.sun.v_N_km_s, right.sun.r_N_km, right.sun.v_N_km_s);
  moon_ = CubicHermite<Vec3>::fit(t0, h, left.moon.r_N_km, left.moon.v_N_km_s, right.moon.r_N_km, right.moon.v_N_km_s);
  ephemeris_k_ = k;
}

Jet<SkyStack> SkyModel::skyKnot(std::int64_t k) {
  const double t = static_cast<double>(k) * options_.knot_s;
  const auto ke = static_cast<std::int64_t>(std::floor(t / options_.ephemeris_knot_s));
  if (ke != ephemeris_k_) fitEphemeris(ke);
  SkyState s;
  if (orbit_) {
    const Jet<Vec3> sc = jetOf(orbit_->at(t));
    assemble(s, t, &sc, sun_.eval(t), moon_.eval(t));
  } else {
    assemble(s, t, nullptr, sun_.eval(t), moon_.eval(t));
  }
  return s.jet;
}

std::int64_t SkyModel::segmentOf(double t) const {
  const double h = options_.knot_s;
  auto k = static_cast<std::int64_t>(std::floor(t / h));
  // t/h rounds: settle k by the products the cache tests with.
  while (t < static_cast<double>(k) * h) --k;
  while (t >= static_cast<double>(k + 1) * h) ++k;
  return k;
}

void SkyModel::fitSky(std::int64_t k) {
  const double h = options_.knot_s;
  const Jet<SkyStack> left = (k == sky_k_ + 1 && sky_k_ != kNoSegment) ? sky_right_ : skyKnot(k);
  sky_right_ = skyKnot(k + 1);
  sky_t0_ = static_cast<double>(k) * h;
  sky_t1_ = static_cast<double>(k + 1) * h;
  sky_ = QuinticHermite<SkyStack>::fit(sky_t0_, h, left, sky_right_);
  sky_k_ = k;
}

Status SkyModel::update(double t_s) {
  if (!timeInDomain(t_s)) return kBadSkyTime;
  if (!(t_s >= sky_t0_ && t_s < sky_t1_)) fitSky(segmentOf(t_s));
  sky_.eval(t_s, state_.jet);
  state_.t_s = t_s;
  state_.has_orbit = orbit_.has_value();
  if (state_.has_orbit) {
    const Jet<SkyStack>& j = state_.jet;
    state_.limb = limbFromSine(j.x(kStackLimbSine), j.dx(kStackLimbSine), j.ddx(kStackLimbSine));
  }
  return Status::success();
}

Result<SkyState> SkyModel::exact(double t_s) const {
  if (!timeInDomain(t_s)) return kBadSkyTime;
  const double dt = kBodyAccelerationStep_s;
  auto jet = [&](auto&& at) {
    const BodyPositionVelocity mid = at(t_s), before = at(t_s - dt), after = at(t_s + dt);
    return Jet<Vec3>{mid.r_N_km, mid.v_N_km_s, (after.v_N_km_s - before.v_N_km_s) / (2.0 * dt)};
  };
  const Jet<Vec3> sun = jet([&](double t) { return sunGeocentric(epoch_.tdb(t)); });
  const Jet<Vec3> moon = jet([&](double t) { return moonGeocentric(epoch_.tt(t)); });
  SkyState s;
  if (orbit_) {
    const Jet<Vec3> sc = jetOf(orbit_->at(t_s));
    assemble(s, t_s, &sc, sun, moon);
  } else {
    assemble(s, t_s, nullptr, sun, moon);
  }
  return s;
}

}  // namespace keepout::sky
