// The loader's [controller]: the law, the gains of the paper's law and the
// tables of the baselines, [controller.kulumani-lee] and
// [controller.geometric-pd]. Every table is read whatever the law.

#include "loader_parts.hpp"

namespace keepout::detail {

namespace {

/// [controller.kulumani-lee]: the computed defaults scale with the inertia (defaultKulumaniLeeConfig).
KulumaniLeeConfig readKulumaniLee(const Section& k, const Mat3& inertia_B) {
  KulumaniLeeConfig c = defaultKulumaniLeeConfig(inertia_B);
  c.G = k.vec3("G", c.G);
  c.kp = k.number("kp", c.kp);
  c.kv = k.number("kv", c.kv);
  c.alpha = k.number("alpha");
  c.kd = k.number("kd", c.kd);
  c.c = k.number("c", c.c);
  c.adaptive = k.boolean("adaptive");
  return c;
}

/// [controller.geometric-pd]: the computed defaults scale with the inertia (defaultGeometricPdConfig).
GeometricPdConfig readGeometricPd(const Section& g, const Mat3& inertia_B) {
  GeometricPdConfig c = defaultGeometricPdConfig(inertia_B);
  c.kR = g.number("kR", c.kR);
  c.kW = g.number("kW", c.kW);
  return c;
}

}  // namespace

void readController(const Section& c, Scenario& s) {
  if (!lawFromString(c.choice("law"), s.controller.law))  // the schema's choices are the law names
    c.fail("law", mustText(c.entry("law")));
  s.controller.scalar = c.choice("scalar") == "float" ? ScalarKind::Float : ScalarKind::Double;
  s.controller.kulumani_lee = readKulumaniLee(c.sub("kulumani-lee"), s.inertia_B);
  s.controller.geometric_pd = readGeometricPd(c.sub("geometric-pd"), s.inertia_B);
  FtsmcConfig& f = s.controller.ftsmc;
  f = withFtsmcVariant(f, s.controller.law);
  f.tracking_epsilon = c.number("tracking_epsilon");
  f.alpha = c.number("alpha");
  f.sliding.beta1 = c.number("beta1");
  f.sliding.beta2 = c.number("beta2");
  f.beta3 = c.number("beta3");
  f.beta4 = c.number("beta4");
  f.sliding.p = c.number("p");
  f.sliding.q = c.number("q");
  f.p1 = c.number("p1");
  f.q1 = c.number("q1");
  f.sliding.epsilon = c.number("epsilon");
  f.psi_max = c.number("psi_max");
  f.boundary_layer = c.number("boundary_layer");
  const std::optional<double> lambda = c.numberOrAuto("lambda");
  s.controller.lambda_auto = !lambda;
  if (lambda) f.lambda = *lambda;
  f.inertia_B = s.inertia_B;
  f.tau_bar_d = s.disturbance_bound;
}

}  // namespace keepout::detail
