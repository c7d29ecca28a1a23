#pragma once
// The one table of the laws' scalar gains. Each row names a gain as the C
// interface spells it (keepout.h), the member of the C++ config that holds
// it, its domain and, for ftsmc, its default. It is read four ways, so that a
// gain is written once:
//   - the C++ configs take their defaults from it (FtsmcConfigT, SlidingGainsT:
//     defaults::ftsmc::<name>);
//   - the C interface's _default functions copy each row's member from the
//     C++ default, and its init functions check each row's domain and copy it
//     back (src/control/c_api_body.hpp);
//   - tests/test_capi.cpp checks, row by row and by name, that the member is
//     the C field's namesake and that the C default is the C++ one.
// The baselines' defaults scale with the inertia (defaultKulumaniLeeConfig,
// defaultGeometricPdConfig), so their rows carry no value. Fields that are
// not scalars (inertia_B, G, the variant, the adaptive flag) are handled by
// name where they are used.
//
// X(c_field, cpp_member, domain[, default]). The rows are in the C struct's
// order: the C interface asserts, from their offsets, that they tile the
// struct after its non-scalar fields, so a field added to one and not the
// other does not compile.

namespace keepout {

/// A gain's domain, as the C init checks it and the scenario schema states it.
enum class GainDomain {
  Positive,     // (0, inf)
  NonNegative,  // [0, inf)
  OpenUnit,     // (0, 1)
  AboveOne,     // (1, inf)
};

// The paper's law (ftsmc.hpp), defaults of eq. (control_law)'s gains as the
// scenario schema documents them (docs/scenario.md).
#define KEEPOUT_FTSMC_GAINS(X)                                \
  X(alpha, alpha, Positive, 20.0)                             \
  X(beta1, sliding.beta1, Positive, 0.05)                     \
  X(beta2, sliding.beta2, Positive, 0.05)                     \
  X(p, sliding.p, OpenUnit, 0.6)                              \
  X(q, sliding.q, AboveOne, 1.4)                              \
  X(epsilon, sliding.epsilon, Positive, 0.01)                 \
  X(beta3, beta3, Positive, 2.0)                              \
  X(beta4, beta4, Positive, 2.0)                              \
  X(p1, p1, OpenUnit, 0.6)                                    \
  X(q1, q1, AboveOne, 1.4)                                    \
  X(lambda, lambda, Positive, 1e-3)                           \
  X(psi_max, psi_max, Positive, 10.0)                         \
  X(boundary_layer, boundary_layer, NonNegative, 0.0)         \
  X(tau_bar_d, tau_bar_d, NonNegative, 0.9)                   \
  X(tracking_epsilon, tracking_epsilon, Positive, 0.5)

// Kulumani and Lee's law (kulumani_lee.hpp), after inertia_B and G.
#define KEEPOUT_KULUMANI_LEE_GAINS(X) \
  X(kp, kp, Positive)                 \
  X(kv, kv, Positive)                 \
  X(alpha, alpha, Positive)           \
  X(kd, kd, Positive)                 \
  X(c, c, Positive)

// Lee's geometric PD law (geometric_pd.hpp), after inertia_B.
#define KEEPOUT_GEOMETRIC_PD_GAINS(X) \
  X(kR, kR, Positive)                 \
  X(kW, kW, Positive)

namespace defaults::ftsmc {
#define KEEPOUT_GAIN_DEFAULT(c_field, cpp_member, domain, value) inline constexpr double c_field = value;
KEEPOUT_FTSMC_GAINS(KEEPOUT_GAIN_DEFAULT)
#undef KEEPOUT_GAIN_DEFAULT
}  // namespace defaults::ftsmc

}  // namespace keepout
