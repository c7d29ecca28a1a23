// The loader's sky: [epoch], [orbit] and the body constraints (`body =
// "sun" | "moon" | "earth"` in [[keep_out]] and [[keep_in]]); docs/sky.md,
// "What the simulator does".

#include "loader_parts.hpp"
#include "keepout/simulation/checked.hpp"
#include "keepout/simulation/environment.hpp"
#include "keepout/sky/constants.hpp"

namespace keepout::detail {

namespace {

/// The orbit of [orbit]: elements, a circular altitude, or a state. Each
/// refusal of the sky names the key that set it.
sky::Orbit readOrbit(const Section& o) {
  const sky::OrbitModel model = o.choice("model") == "j2" ? sky::OrbitModel::J2 : sky::OrbitModel::Kepler;
  const int forms = o.has("a_km") + o.has("altitude_km") + (o.has("r_km") || o.has("v_km_s"));
  if (forms != 1)
    o.failAs("a_km", "<missing>",
             "give exactly one of a_km (with e), altitude_km (circular), or r_km with v_km_s (the state in N)");
  if (o.has("r_km") || o.has("v_km_s")) {
    for (const char* k : {"e", "i_deg", "raan_deg", "argp_deg", "nu_deg"})
      if (o.has(k)) o.fail(k, "not used with r_km and v_km_s: give either the elements or the state");
    if (!o.has("r_km")) o.fail("r_km", "required with v_km_s: give r_km = [x, y, z] (km, in N)");
    if (!o.has("v_km_s")) o.fail("v_km_s", "required with r_km: give v_km_s = [x, y, z] (km/s, in N)");
    const Vec3 r = o.vec3("r_km"), v = o.vec3("v_km_s");
    const Result<sky::Orbit> orbit = sky::Orbit::fromState(model, r, v);
    if (!orbit) o.fail("v_km_s", fmt::format("{} (with r_km = {})", orbit.error().message, o.shown("r_km")));
    return *orbit;
  }
  const double i = o.number("i_deg"), raan = o.number("raan_deg"), argp = o.number("argp_deg"), nu = o.number("nu_deg");
  if (o.has("altitude_km")) {
    if (o.has("e")) o.fail("e", "not used with altitude_km (a circular orbit): give a_km and e instead");
    const Result<sky::Orbit> orbit = sky::Orbit::circular(model, o.number("altitude_km"), i, raan, argp + nu);
    if (!orbit) o.fail("altitude_km", orbit.error().message);
    return *orbit;
  }
  const double a = o.number("a_km"), e = o.number("e");
  const Result<sky::Orbit> orbit = sky::Orbit::fromElements(model, {a, e, i, raan, argp, nu});
  if (!orbit)
    o.fail("a_km", fmt::format("{} (with e = {:.6g}: perigee a (1 - e) = {:.6g} km)",
                               orbit.error().message, e, a * (1.0 - e)));
  return *orbit;
}

}  // namespace

void readSky(const Section& top, Scenario& s) {
  const Section ep = top.sub("epoch"), orbit = top.sub("orbit");
  if (!ep.present()) {
    if (orbit.present()) top.failAs("epoch", "<missing>", "[orbit] needs the run's date: add [epoch] utc = \"2027-06-01T00:00:00Z\"");
    return;
  }
  const std::string utc = ep.string("utc", "");
  const Result<sky::Epoch> epoch = sky::Epoch::parse(utc);
  if (!epoch) ep.fail("utc", epoch.error().message);
  std::optional<sky::Orbit> o;
  if (orbit.present()) o = readOrbit(orbit);
  s.sky = checked(sky::SkyModel::create(*epoch, o), s.source);
}

void readBody(const Section& c, Scenario& s, int index, double half_rad) {
  if (c.has("axis")) c.fail("body", "give either body or axis, not both: the body's direction is the axis");
  if (c.has("axis_rate")) c.fail("body", "give either body or axis_rate, not both: the sky moves the body's axis");
  const std::string name = c.choice("body");
  if (!s.sky)
    c.fail("body", "a body constraint needs the run's date: add [epoch] utc = \"YYYY-MM-DDTHH:MM:SSZ\" (docs/sky.md)");
  const sky::Body body = name == "sun" ? sky::Body::Sun : name == "moon" ? sky::Body::Moon : sky::Body::Earth;
  if (body == sky::Body::Earth) {
    if (!s.sky->orbit())
      c.fail("body", "\"earth\" needs the spacecraft's position: add an [orbit] table (docs/scenario.md)");
    // The largest limb radius is at perigee; the cone must stay below pi there.
    const sky::Orbit& o = *s.sky->orbit();
    const double rho_max = std::asin(sky::kEarthRadius / (o.semiMajorAxis_km() * (1.0 - o.eccentricity())));
    if (!(half_rad + rho_max < std::numbers::pi))
      c.fail("half_angle_deg", fmt::format("plus the Earth limb's radius at perigee ({:.6g} deg) is {:.6g} deg: the "
                                           "sum must stay below 180 deg",
                                           rho_max / kRadPerDeg, (half_rad + rho_max) / kRadPerDeg));
  }
  s.cone_bodies[static_cast<std::size_t>(index)] = BodyBinding{true, body, half_rad};
}

void placeBodies(Scenario& s) {
  if (!s.sky || !hasBodyCones(s)) return;
  sky::SkyModel at0 = *s.sky;
  checked(at0.update(0.0), s.source);
  checked(placeBodyCones(s, at0.state(), s.cones), s.source);
}

void checkSkyDuration(const Section& simulation, const Scenario& s) {
  if (!s.sky) return;
  const double T = s.sim.duration;
  const Result<sky::UtcString> end = s.sky->epoch().formatUtc(T, 3);
  if (!end || !(T <= sky::kMaxSkyTime_s))
    simulation.failAs("duration", fmt::format("{:.6g}", T),
                      fmt::format("the run must end within the sky's range (by 2100-12-31 and within {:.3g} s of "
                                  "the epoch): shorten it or move [epoch]",
                                  sky::kMaxSkyTime_s));
}

void checkEpochSpread(const Section& m, const Scenario& s) {
  if (!m.has("epoch_spread_s")) return;
  if (!s.sky)
    m.fail("epoch_spread_s",
           "disperses the run's date, which needs [epoch]: add [epoch] utc = \"YYYY-MM-DDTHH:MM:SSZ\" (docs/montecarlo.md)");
  const double last = s.montecarlo.epoch_spread_s + s.sim.duration;  // the latest instant of a dispersed run [s]
  if (!(last <= sky::kMaxSkyTime_s) || !s.sky->epoch().formatUtc(last, 3))
    m.fail("epoch_spread_s", fmt::format("plus simulation.duration ({:.6g} s) must end within the sky's range (by "
                                         "2100-12-31 and within {:.3g} s of the epoch): reduce the spread or move [epoch]",
                                         s.sim.duration, sky::kMaxSkyTime_s));
}

}  // namespace keepout::detail
