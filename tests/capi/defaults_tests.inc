// The C interface's configs against the C++ ones, for one scalar, through
// the gain table (include/keepout/control/gain_table.hpp): included by
// tests/test_capi.cpp (double) and tests/test_capi_float.cpp
// (KEEPOUT_REAL_FLOAT, the _f32 names), with KEEPOUT_CAPI_SUITE the suite's
// name. The rest of keepout.h is tested from C (tests/capi/test_capi.c).

namespace {

using R = keepout_real;

// The table maps each C field to its namesake: the C++ member is the field's
// name, or a path that ends in ".<name>" (sliding.beta1 for beta1).
bool namesake(std::string_view c_field, std::string_view cpp_member) {
  if (cpp_member == c_field) return true;
  return cpp_member.size() > c_field.size() && cpp_member.ends_with(c_field) &&
         cpp_member[cpp_member.size() - c_field.size() - 1] == '.';
}

template <typename C>
void fillNaN(C& c) {
  std::memset(static_cast<void*>(&c), 0xff, sizeof c);  // every keepout_real a NaN, every int32_t -1
}

// A value outside each domain, for the refusal of each row.
double outside(GainDomain d) {
  switch (d) {
    case GainDomain::Positive: return 0.0;
    case GainDomain::NonNegative: return -1.0;
    case GainDomain::OpenUnit: return 1.0;
    case GainDomain::AboveOne: return 1.0;
  }
  return NAN;
}

Mat3 inertiaOf(const R a[3][3]) {
  Mat3 m;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) m(i, j) = static_cast<double>(a[i][j]);
  return m;
}

keepout_cone_set oneCone() {
  keepout_cone_set c{};
  c.sensor_count = 1;
  c.sensors_B[0][0] = R(1);
  c.count = 1;
  c.cones[0].axis_N[1] = R(1);
  c.cones[0].half_angle_rad = R(0.3);
  return c;
}

const Mat3 kInertia = (Mat3() << 90, 1, 0, 1, 110, 2, 0, 2, 70).finished();  // [kg*m^2]

}  // namespace

TEST(KEEPOUT_CAPI_SUITE, FtsmcDefaultsAreTheCppDefaultsByName) {
  keepout_ftsmc_config c;
  fillNaN(c);  // a field that the default leaves unwritten stays NaN and fails below
  keepout_ftsmc_config_default(&c);
  const FtsmcConfigT<R> d;
  EXPECT_EQ(c.variant, KEEPOUT_FTSMC);
  EXPECT_TRUE(d.constrained && !d.tracking) << "KEEPOUT_FTSMC is the C++ default variant";
  EXPECT_EQ(inertiaOf(c.inertia_B), d.inertia_B.template cast<double>());
  int rows = 0;
#define KEEPOUT_ROW(c_field, cpp_member, domain, value)                                   \
  ++rows;                                                                                 \
  EXPECT_TRUE(namesake(#c_field, #cpp_member)) << #c_field " is held by " #cpp_member;    \
  EXPECT_EQ(c.c_field, d.cpp_member) << #c_field;                                         \
  EXPECT_EQ(d.cpp_member, static_cast<R>(value)) << "the C++ default of " #cpp_member " is the table's";
  KEEPOUT_FTSMC_GAINS(KEEPOUT_ROW)
#undef KEEPOUT_ROW
  EXPECT_EQ(rows, 15);
}

TEST(KEEPOUT_CAPI_SUITE, FtsmcInitRefusesEachGainOutsideItsDomainByName) {
  const keepout_cone_set cones = oneCone();
  keepout_ftsmc_config good;
  keepout_ftsmc_config_default(&good);
  keepout_law law;
  char error[256];
  ASSERT_EQ(keepout_law_init_ftsmc(&law, &good, &cones, error, sizeof error), KEEPOUT_OK);
#define KEEPOUT_ROW(c_field, cpp_member, domain, value)                                                        \
  {                                                                                                            \
    keepout_ftsmc_config bad = good;                                                                           \
    bad.c_field = static_cast<R>(outside(GainDomain::domain));                                                 \
    EXPECT_EQ(keepout_law_init_ftsmc(&law, &bad, &cones, error, sizeof error), KEEPOUT_INVALID_ARGUMENT);      \
    EXPECT_TRUE(std::string_view(error).starts_with("keepout_ftsmc_config." #c_field " = ")) << error;         \
    bad.c_field = static_cast<R>(NAN);                                                                         \
    EXPECT_EQ(keepout_law_init_ftsmc(&law, &bad, &cones, error, sizeof error), KEEPOUT_INVALID_ARGUMENT);      \
    EXPECT_TRUE(std::string_view(error).starts_with("keepout_ftsmc_config." #c_field " = nan")) << error;      \
  }
  KEEPOUT_FTSMC_GAINS(KEEPOUT_ROW)
#undef KEEPOUT_ROW
}

TEST(KEEPOUT_CAPI_SUITE, BaselineDefaultsAreTheCppDefaultsForTheInertiaByName) {
  keepout_kulumani_lee_config k;
  keepout_geometric_pd_config g;
  fillNaN(k);
  fillNaN(g);
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) k.inertia_B[i][j] = g.inertia_B[i][j] = static_cast<R>(kInertia(i, j));
  ASSERT_EQ(keepout_kulumani_lee_config_default(&k), KEEPOUT_OK);
  ASSERT_EQ(keepout_geometric_pd_config_default(&g), KEEPOUT_OK);
  const KulumaniLeeConfigT<R> kd = defaultKulumaniLeeConfig(kInertia).cast<R>();
  const GeometricPdConfigT<R> gd = defaultGeometricPdConfig(kInertia).cast<R>();
  EXPECT_EQ(inertiaOf(k.inertia_B), kInertia) << "the inertia is the caller's (integers: exact in float)";
  EXPECT_EQ(Vec3T<R>(k.G[0], k.G[1], k.G[2]), kd.G);
  EXPECT_EQ(k.adaptive, kd.adaptive ? 1 : 0);
#define KEEPOUT_ROW(c_field, cpp_member, domain)                                       \
  EXPECT_TRUE(namesake(#c_field, #cpp_member)) << #c_field " is held by " #cpp_member; \
  EXPECT_EQ(k.c_field, kd.cpp_member) << #c_field;
  KEEPOUT_KULUMANI_LEE_GAINS(KEEPOUT_ROW)
#undef KEEPOUT_ROW
#define KEEPOUT_ROW(c_field, cpp_member, domain)                                       \
  EXPECT_TRUE(namesake(#c_field, #cpp_member)) << #c_field " is held by " #cpp_member; \
  EXPECT_EQ(g.c_field, gd.cpp_member) << #c_field;
  KEEPOUT_GEOMETRIC_PD_GAINS(KEEPOUT_ROW)
#undef KEEPOUT_ROW
  EXPECT_GT(g.kR, R(0.1)) << "the gains scale with the largest moment (~110 kg m^2), not the unit inertia's";
}

TEST(KEEPOUT_CAPI_SUITE, BaselineInitsRefuseEachGainOutsideItsDomainByName) {
  const keepout_cone_set cones = oneCone();
  keepout_kulumani_lee_config k{};
  keepout_geometric_pd_config g{};
  for (int i = 0; i < 3; ++i) k.inertia_B[i][i] = g.inertia_B[i][i] = R(1);
  ASSERT_EQ(keepout_kulumani_lee_config_default(&k), KEEPOUT_OK);
  ASSERT_EQ(keepout_geometric_pd_config_default(&g), KEEPOUT_OK);
  keepout_law law;
  char error[256];
  ASSERT_EQ(keepout_law_init_kulumani_lee(&law, &k, &cones, error, sizeof error), KEEPOUT_OK);
  ASSERT_EQ(keepout_law_init_geometric_pd(&law, &g, error, sizeof error), KEEPOUT_OK);
#define KEEPOUT_ROW(c_field, cpp_member, domain)                                                                    \
  {                                                                                                                 \
    keepout_kulumani_lee_config bad = k;                                                                            \
    bad.c_field = static_cast<R>(outside(GainDomain::domain));                                                      \
    EXPECT_EQ(keepout_law_init_kulumani_lee(&law, &bad, &cones, error, sizeof error), KEEPOUT_INVALID_ARGUMENT);    \
    EXPECT_TRUE(std::string_view(error).starts_with("keepout_kulumani_lee_config." #c_field " = ")) << error;      \
  }
  KEEPOUT_KULUMANI_LEE_GAINS(KEEPOUT_ROW)
#undef KEEPOUT_ROW
#define KEEPOUT_ROW(c_field, cpp_member, domain)                                                               \
  {                                                                                                            \
    keepout_geometric_pd_config bad = g;                                                                       \
    bad.c_field = static_cast<R>(outside(GainDomain::domain));                                                 \
    EXPECT_EQ(keepout_law_init_geometric_pd(&law, &bad, error, sizeof error), KEEPOUT_INVALID_ARGUMENT);       \
    EXPECT_TRUE(std::string_view(error).starts_with("keepout_geometric_pd_config." #c_field " = ")) << error; \
  }
  KEEPOUT_GEOMETRIC_PD_GAINS(KEEPOUT_ROW)
#undef KEEPOUT_ROW
}

// Every entry point is declared noexcept in C++ (KEEPOUT_NOEXCEPT), so no
// exception can cross into C: the declarations, checked at compile time.
static_assert(noexcept(keepout_version()) && noexcept(keepout_status_string(0)));
static_assert(noexcept(keepout_ftsmc_config_default(nullptr)) && noexcept(keepout_kulumani_lee_config_default(nullptr)) &&
              noexcept(keepout_geometric_pd_config_default(nullptr)));
static_assert(noexcept(keepout_law_init_ftsmc(nullptr, nullptr, nullptr, nullptr, 0)) &&
              noexcept(keepout_law_init_kulumani_lee(nullptr, nullptr, nullptr, nullptr, 0)) &&
              noexcept(keepout_law_init_geometric_pd(nullptr, nullptr, nullptr, 0)));
static_assert(noexcept(keepout_law_reset(nullptr)) &&
              noexcept(keepout_law_update(nullptr, nullptr, nullptr, R(0), nullptr)) &&
              noexcept(keepout_law_internal_state(nullptr, nullptr)) &&
              noexcept(keepout_law_set_internal_state(nullptr, nullptr)) &&
              noexcept(keepout_law_internal_state_rate(nullptr, nullptr, nullptr, nullptr, R(0), nullptr)) &&
              noexcept(keepout_ftsmc_smallest_lambda(nullptr, nullptr, nullptr, nullptr)));
static_assert(noexcept(keepout_safety_filter_init(nullptr, nullptr, nullptr, nullptr, 0)) &&
              noexcept(keepout_safety_filter_apply(nullptr, nullptr, nullptr, R(0), nullptr)));
