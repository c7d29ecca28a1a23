// The C interface's defaults are the C++ library's, field by field (the
// rest of keepout.h is tested from C, tests/capi/test_capi.c).

#include <gtest/gtest.h>

#include "keepout/control/law.hpp"
#include "keepout/keepout.h"

using namespace keepout;

namespace {
Mat3 fromC(const double a[3][3]) {
  Mat3 m;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) m(i, j) = a[i][j];
  return m;
}
}  // namespace

TEST(CApi, FtsmcDefaultsAreTheCppDefaults) {
  keepout_ftsmc_config c;
  keepout_ftsmc_config_default(&c);
  const FtsmcConfig d;
  EXPECT_EQ(c.variant, KEEPOUT_FTSMC);
  EXPECT_EQ(fromC(c.inertia_B), d.inertia_B);
  EXPECT_EQ(c.alpha, d.alpha);
  EXPECT_EQ(c.beta1, d.sliding.beta1);
  EXPECT_EQ(c.beta2, d.sliding.beta2);
  EXPECT_EQ(c.p, d.sliding.p);
  EXPECT_EQ(c.q, d.sliding.q);
  EXPECT_EQ(c.epsilon, d.sliding.epsilon);
  EXPECT_EQ(c.beta3, d.beta3);
  EXPECT_EQ(c.beta4, d.beta4);
  EXPECT_EQ(c.p1, d.p1);
  EXPECT_EQ(c.q1, d.q1);
  EXPECT_EQ(c.lambda, d.lambda);
  EXPECT_EQ(c.psi_max, d.psi_max);
  EXPECT_EQ(c.boundary_layer, d.boundary_layer);
  EXPECT_EQ(c.tau_bar_d, d.tau_bar_d);
  EXPECT_EQ(c.tracking_epsilon, d.tracking_epsilon);
  EXPECT_TRUE(d.constrained && !d.tracking) << "KEEPOUT_FTSMC is the C++ default variant";
}

TEST(CApi, BaselineDefaultsScaleWithTheInertia) {
  const Mat3 J = (Mat3() << 90, 1, 0, 1, 110, 2, 0, 2, 70).finished();
  keepout_kulumani_lee_config k{};
  keepout_geometric_pd_config g{};
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) k.inertia_B[i][j] = g.inertia_B[i][j] = J(i, j);
  ASSERT_EQ(keepout_kulumani_lee_config_default(&k), KEEPOUT_OK);
  ASSERT_EQ(keepout_geometric_pd_config_default(&g), KEEPOUT_OK);
  const KulumaniLeeConfig kd = defaultKulumaniLeeConfig(J);
  const GeometricPdConfig gd = defaultGeometricPdConfig(J);
  EXPECT_EQ(fromC(k.inertia_B), J);
  EXPECT_EQ(Vec3(k.G[0], k.G[1], k.G[2]), kd.G);
  EXPECT_EQ(k.kp, kd.kp);
  EXPECT_EQ(k.kv, kd.kv);
  EXPECT_EQ(k.alpha, kd.alpha);
  EXPECT_EQ(k.kd, kd.kd);
  EXPECT_EQ(k.c, kd.c);
  EXPECT_EQ(k.adaptive, kd.adaptive ? 1 : 0);
  EXPECT_EQ(g.kR, gd.kR);
  EXPECT_EQ(g.kW, gd.kW);
  EXPECT_GT(g.kR, 0.1) << "the gains scale with the largest moment (~110 kg m^2), not the unit inertia's";
}
