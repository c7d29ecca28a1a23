// The C interface of include/keepout/keepout.h over the C++ laws and filter.
// Each instance is the C++ object itself, built by placement new in the
// caller's storage after a magic word that marks it initialised; nothing is
// allocated and nothing is global. Every entry point is noexcept: the
// configs are checked field by field here, before any C++ constructor runs,
// so the C++ boundary checks (which throw) are never reached from C.

#include "keepout/keepout.h"

#include <numbers>
#include <Eigen/Eigenvalues>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <new>
#include <stdexcept>

#include "keepout/control/ftsmc.hpp"
#include "keepout/control/geometric_pd.hpp"
#include "keepout/control/kulumani_lee.hpp"
#include "keepout/control/law.hpp"
#include "keepout/control/safety_filter.hpp"
#include "keepout/limits.hpp"
#include "keepout/tolerances.hpp"

namespace keepout {
namespace {

static_assert(KEEPOUT_MAX_CONES == kMaxCones);
static_assert(KEEPOUT_OK == static_cast<int>(DomainStatus::Ok) &&
              KEEPOUT_ANTIPODAL == static_cast<int>(DomainStatus::Antipodal) &&
              KEEPOUT_INSIDE_CONE == static_cast<int>(DomainStatus::InsideCone) &&
              KEEPOUT_PSI_MAX_REACHED == static_cast<int>(DomainStatus::PsiMaxReached) &&
              KEEPOUT_NON_FINITE == static_cast<int>(DomainStatus::NonFinite),
              "keepout_status mirrors DomainStatus");

// "keepout law" and "keepout filter" in ASCII: the storage holds a live object.
constexpr std::uint64_t kLawMagic = 0x6b656570'6f75746cULL;
constexpr std::uint64_t kFilterMagic = 0x6b656570'6f757466ULL;

enum class Kind : std::uint32_t { Ftsmc = 1, KulumaniLee = 2, GeometricPd = 3 };

struct LawSlot {
  std::uint64_t magic;
  Kind kind;
  union Object {
    Object() {}
    // The laws hold no resource; an instance is dropped without a destructor.
    ~Object() {}
    FtsmcController ftsmc;
    KulumaniLeeController kulumani_lee;
    GeometricPdController geometric_pd;
  } object;
};
struct FilterSlot {
  std::uint64_t magic;
  SafetyFilter filter;
};
static_assert(sizeof(LawSlot) <= KEEPOUT_LAW_STORAGE_BYTES && alignof(LawSlot) <= alignof(keepout_law),
              "raise KEEPOUT_LAW_STORAGE_BYTES");
static_assert(sizeof(FilterSlot) <= KEEPOUT_FILTER_STORAGE_BYTES &&
              alignof(FilterSlot) <= alignof(keepout_safety_filter),
              "raise KEEPOUT_FILTER_STORAGE_BYTES");

// The magic word is read by memcpy, so storage never initialised is read as
// bytes, not as an object that does not exist.
bool hasMagic(const unsigned char* bytes, std::uint64_t magic) {
  std::uint64_t m = 0;
  std::memcpy(&m, bytes, sizeof m);
  return m == magic;
}
void clearMagic(unsigned char* bytes) { std::memset(bytes, 0, sizeof(std::uint64_t)); }

LawSlot* slot(keepout_law* law) {
  return hasMagic(law->opaque_.bytes, kLawMagic) ? std::launder(reinterpret_cast<LawSlot*>(law->opaque_.bytes))
                                                 : nullptr;
}
const LawSlot* slot(const keepout_law* law) {
  return hasMagic(law->opaque_.bytes, kLawMagic)
             ? std::launder(reinterpret_cast<const LawSlot*>(law->opaque_.bytes))
             : nullptr;
}
const FilterSlot* slot(const keepout_safety_filter* f) {
  return hasMagic(f->opaque_.bytes, kFilterMagic)
             ? std::launder(reinterpret_cast<const FilterSlot*>(f->opaque_.bytes))
             : nullptr;
}

Mat3 toMat3(const double a[3][3]) {
  Mat3 m;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) m(i, j) = a[i][j];
  return m;
}
Vec3 toVec3(const double a[3]) { return Vec3(a[0], a[1], a[2]); }
void put(const Vec3& v, double out[3]) {
  for (int i = 0; i < 3; ++i) out[i] = v[i];
}
AttitudeState toState(const keepout_state& x) { return {toMat3(x.R_NB), toVec3(x.omega_BN_B)}; }
AttitudeReference toReference(const keepout_reference& r) {
  return {toMat3(r.R_ND), toVec3(r.omega_DN_D), toVec3(r.omega_dot_DN_D)};
}

// The field checks of the init functions: the first failure writes its
// one-line message (field, value, what is allowed) and later checks are
// skipped, so the message is about the first bad field in the struct's order.
class FieldCheck {
 public:
  FieldCheck(const char* type, char* error, std::size_t size) : type_(type), error_(error), size_(size) {}
  bool ok() const { return ok_; }

  void number(const char* field, double v, double lo, double hi, bool lo_open, bool hi_open, const char* allowed) {
    if (!ok_) return;
    const bool above = lo_open ? v > lo : v >= lo;
    const bool below = hi_open ? v < hi : v <= hi;
    if (!(std::isfinite(v) && above && below)) fail("%s.%s = %.17g: must be %s", type_, field, v, allowed);
  }
  void holds(const char* field, double v, bool good, const char* allowed) {
    if (ok_ && !(std::isfinite(v) && good)) fail("%s.%s = %.17g: must be %s", type_, field, v, allowed);
  }
  void positive(const char* field, double v) { number(field, v, 0.0, INFINITY, true, true, "finite and > 0"); }
  void nonNegative(const char* field, double v) { number(field, v, 0.0, INFINITY, false, true, "finite and >= 0"); }
  void flag(const char* field, std::int32_t v) {
    if (ok_ && v != 0 && v != 1) fail("%s.%s = %d: must be 0 or 1", type_, field, static_cast<int>(v));
  }
  void choice(const char* field, std::int32_t v, std::int32_t n, const char* allowed) { within(field, v, 0, n - 1, allowed); }
  void within(const char* field, std::int32_t v, std::int32_t lo, std::int32_t hi, const char* allowed) {
    if (ok_ && (v < lo || v > hi)) fail("%s.%s = %d: must be %s", type_, field, static_cast<int>(v), allowed);
  }
  void finiteVector(const char* field, const double v[3]) {
    if (ok_ && !toVec3(v).allFinite())
      fail("%s.%s = [%.17g, %.17g, %.17g]: must be finite", type_, field, v[0], v[1], v[2]);
  }
  void vector(const char* field, const double v[3], const char* allowed, bool positive_components) {
    if (!ok_) return;
    const Vec3 x = toVec3(v);
    // The norm must be finite too: the C++ side normalises these vectors.
    const bool good = x.allFinite() && std::isfinite(x.norm()) &&
                      (positive_components ? x.minCoeff() > 0.0 : x.norm() > 0.0);
    if (!good) fail("%s.%s = [%.17g, %.17g, %.17g]: must be %s", type_, field, v[0], v[1], v[2], allowed);
  }
  // Symmetric to tol::kInertiaSymmetry (as the scenario loader asks) and
  // positive-definite. The eigen-solver is fixed-size: it allocates nothing.
  void inertia(const char* field, const double a[3][3]) {
    if (!ok_) return;
    const Mat3 J = toMat3(a);
    if (!J.allFinite()) return fail("%s.%s: must be finite", type_, field);
    const double scale = J.cwiseAbs().maxCoeff();
    if ((J - J.transpose()).cwiseAbs().maxCoeff() > tol::kInertiaSymmetry * scale)
      return fail("%s.%s: must be symmetric (|J - J^T| <= %g |J|)", type_, field, tol::kInertiaSymmetry);
    const Eigen::SelfAdjointEigenSolver<Mat3> eig(J, Eigen::EigenvaluesOnly);
    const double smallest = eig.eigenvalues().minCoeff();
    if (!(smallest > 0.0))
      fail("%s.%s: must be positive-definite (smallest eigenvalue %.17g)", type_, field, smallest);
  }
  void cones(const keepout_cone_set& c) {
    if (!ok_) return;
    FieldCheck sub("keepout_cone_set", error_, size_);
    sub.within("sensor_count", c.sensor_count, 1, KEEPOUT_MAX_SENSORS, "in 1 .. KEEPOUT_MAX_SENSORS (8)");
    char name[64];
    for (int k = 0; sub.ok() && k < c.sensor_count; ++k) {
      std::snprintf(name, sizeof name, "sensors_B[%d]", k);
      sub.vector(name, c.sensors_B[k], "finite and non-zero", false);
    }
    sub.choice("count", c.count, KEEPOUT_MAX_CONES + 1, "in 0 .. KEEPOUT_MAX_CONES (16)");
    for (int i = 0; sub.ok() && i < c.count; ++i) {
      const keepout_cone& z = c.cones[i];
      std::snprintf(name, sizeof name, "cones[%d].axis_N", i);
      sub.vector(name, z.axis_N, "finite and non-zero", false);
      std::snprintf(name, sizeof name, "cones[%d].half_angle_rad", i);
      // The scenario loader's smallest cone (limits.hpp): below it the cosine
      // no longer resolves the cone.
      sub.number(name, z.half_angle_rad, limits::kMinHalfAngleDeg * std::numbers::pi / 180.0, std::numbers::pi, false, true,
                 "in [1e-3 deg, pi) (limits.hpp, kMinHalfAngleDeg)");
      std::snprintf(name, sizeof name, "cones[%d].kind", i);
      sub.choice(name, z.kind, 2, "KEEPOUT_KEEP_OUT (0) or KEEPOUT_KEEP_IN (1)");
      std::snprintf(name, sizeof name, "cones[%d].sensor", i);
      sub.within(name, z.sensor, 0, c.sensor_count - 1, "a sensor index, 0 .. sensor_count - 1");
      std::snprintf(name, sizeof name, "cones[%d].axis_rate_N", i);
      sub.finiteVector(name, z.axis_rate_N);
    }
    ok_ = sub.ok();
  }
  // The safety filter's braking backup ends at rest, where a turning axis
  // still closes (docs/constraints.md, C7): SafetyFilter::make refuses them.
  void fixedAxes(const keepout_cone_set& c) {
    for (int i = 0; ok_ && i < c.count; ++i) {
      const double* w = c.cones[i].axis_rate_N;
      if (w[0] != 0.0 || w[1] != 0.0 || w[2] != 0.0)
        fail("keepout_cone_set.cones[%d].axis_rate_N = [%.17g, %.17g, %.17g]: must be zero for the safety filter, "
             "whose braking barrier holds for fixed axes only (docs/constraints.md, C7)",
             i, w[0], w[1], w[2]);
    }
  }

 private:
  template <typename... A>
  void fail(const char* format, A... args) {
    ok_ = false;
    if (error_ && size_ > 0) std::snprintf(error_, size_, format, args...);
  }

  const char* type_;
  char* error_;
  std::size_t size_;
  bool ok_ = true;
};

// As the scenario loader builds it (docs/constraints.md): sensor 0 first,
// then the others, then each constraint on its sensor.
ConeSet toConeSet(const keepout_cone_set& c) {
  ConeSet set(toVec3(c.sensors_B[0]));
  for (int k = 1; k < c.sensor_count; ++k) set.addSensor(toVec3(c.sensors_B[k]));
  for (int i = 0; i < c.count; ++i) {
    const keepout_cone& z = c.cones[i];
    Cone cone = z.kind == KEEPOUT_KEEP_IN ? Cone::keepIn(toVec3(z.axis_N), z.half_angle_rad)
                                          : Cone::fromAxisAngle(toVec3(z.axis_N), z.half_angle_rad);
    cone.axis_rate = toVec3(z.axis_rate_N);
    set.add(cone, z.sensor);
  }
  return set;
}

void putDiagnostics(const ControlOutput& o, keepout_output& out) {
  put(o.tau_B, out.tau_B);
  const ControlDiagnostics& d = o.diag;
  keepout_diagnostics& c = out.diag;
  c.status = static_cast<std::int32_t>(d.status);
  c.cone = d.cone;
  c.tr_Re = d.tr_Re;
  c.psi = d.psi;
  c.psi_x = d.psi_x;
  c.psi_y = d.psi_y;
  c.rho = d.rho;
  c.rho_dot = d.rho_dot;
  c.gamma = d.gamma;
  c.h = d.h;
  put(d.e_r, c.e_r);
  put(d.e_w, c.e_w);
  put(d.S, c.S);
  put(d.e_r_dot, c.e_r_dot);
}

// Starts a law's slot: the magic word stays clear until the object is built.
LawSlot* beginLaw(keepout_law* law, Kind kind) {
  clearMagic(law->opaque_.bytes);
  LawSlot* s = new (law->opaque_.bytes) LawSlot;
  s->magic = 0;
  s->kind = kind;
  return s;
}

keepout_status invalid(unsigned char* bytes) {
  clearMagic(bytes);
  return KEEPOUT_INVALID_ARGUMENT;
}

}  // namespace
}  // namespace keepout

using namespace keepout;

extern "C" {

const char* keepout_version(void) { return KEEPOUT_VERSION; }

const char* keepout_status_string(std::int32_t status) {
  // An int, not the enum: C may pass any value, which the C++ enum (without
  // a fixed underlying type) cannot hold; UBSan found it.
  switch (status) {
    case KEEPOUT_OK:
    case KEEPOUT_ANTIPODAL:
    case KEEPOUT_INSIDE_CONE:
    case KEEPOUT_PSI_MAX_REACHED:
    case KEEPOUT_NON_FINITE: return toString(static_cast<DomainStatus>(status));
    case KEEPOUT_INVALID_ARGUMENT: return "invalid_argument";
    case KEEPOUT_NULL_POINTER: return "null_pointer";
    case KEEPOUT_NOT_INITIALISED: return "not_initialised";
    case KEEPOUT_WRONG_LAW: return "wrong_law";
  }
  return "unknown";
}

void keepout_ftsmc_config_default(keepout_ftsmc_config* config) {
  if (!config) return;
  const FtsmcConfig d;
  keepout_ftsmc_config& c = *config;
  c.variant = KEEPOUT_FTSMC;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) c.inertia_B[i][j] = d.inertia_B(i, j);
  c.alpha = d.alpha;
  c.beta1 = d.sliding.beta1;
  c.beta2 = d.sliding.beta2;
  c.p = d.sliding.p;
  c.q = d.sliding.q;
  c.epsilon = d.sliding.epsilon;
  c.beta3 = d.beta3;
  c.beta4 = d.beta4;
  c.p1 = d.p1;
  c.q1 = d.q1;
  c.lambda = d.lambda;
  c.psi_max = d.psi_max;
  c.boundary_layer = d.boundary_layer;
  c.tau_bar_d = d.tau_bar_d;
  c.tracking_epsilon = d.tracking_epsilon;
}

keepout_status keepout_kulumani_lee_config_default(keepout_kulumani_lee_config* config) {
  if (!config) return KEEPOUT_NULL_POINTER;
  FieldCheck check("keepout_kulumani_lee_config", nullptr, 0);
  check.inertia("inertia_B", config->inertia_B);
  if (!check.ok()) return KEEPOUT_INVALID_ARGUMENT;
  const KulumaniLeeConfig d = defaultKulumaniLeeConfig(toMat3(config->inertia_B));
  put(d.G, config->G);
  config->kp = d.kp;
  config->kv = d.kv;
  config->alpha = d.alpha;
  config->kd = d.kd;
  config->c = d.c;
  config->adaptive = d.adaptive ? 1 : 0;
  return KEEPOUT_OK;
}

keepout_status keepout_geometric_pd_config_default(keepout_geometric_pd_config* config) {
  if (!config) return KEEPOUT_NULL_POINTER;
  FieldCheck check("keepout_geometric_pd_config", nullptr, 0);
  check.inertia("inertia_B", config->inertia_B);
  if (!check.ok()) return KEEPOUT_INVALID_ARGUMENT;
  const GeometricPdConfig d = defaultGeometricPdConfig(toMat3(config->inertia_B));
  config->kR = d.kR;
  config->kW = d.kW;
  return KEEPOUT_OK;
}

keepout_status keepout_law_init_ftsmc(keepout_law* law, const keepout_ftsmc_config* config,
                                      const keepout_cone_set* cones, char* error, std::size_t error_size) {
  if (!law || !config || !cones) return KEEPOUT_NULL_POINTER;
  const keepout_ftsmc_config& c = *config;
  FieldCheck check("keepout_ftsmc_config", error, error_size);
  check.choice("variant", c.variant, 3, "KEEPOUT_FTSMC (0), KEEPOUT_FTSMC_UNCONSTRAINED (1) or KEEPOUT_FTSMC_TRACKING (2)");
  check.inertia("inertia_B", c.inertia_B);
  check.positive("alpha", c.alpha);
  check.positive("beta1", c.beta1);
  check.positive("beta2", c.beta2);
  check.number("p", c.p, 0.0, 1.0, true, true, "in (0, 1)");
  check.number("q", c.q, 1.0, INFINITY, true, true, "finite and > 1");
  check.positive("epsilon", c.epsilon);
  check.positive("beta3", c.beta3);
  check.positive("beta4", c.beta4);
  check.number("p1", c.p1, 0.0, 1.0, true, true, "in (0, 1)");
  check.number("q1", c.q1, 1.0, INFINITY, true, true, "finite and > 1");
  check.positive("lambda", c.lambda);
  check.positive("psi_max", c.psi_max);
  check.nonNegative("boundary_layer", c.boundary_layer);
  check.nonNegative("tau_bar_d", c.tau_bar_d);
  check.positive("tracking_epsilon", c.tracking_epsilon);
  check.cones(*cones);
  if (!check.ok()) return invalid(law->opaque_.bytes);

  constexpr LawKind kVariants[] = {LawKind::Ftsmc, LawKind::FtsmcUnconstrained, LawKind::FtsmcTracking};
  FtsmcConfig f;
  f.inertia_B = toMat3(c.inertia_B);
  f.alpha = c.alpha;
  f.sliding = {c.beta1, c.beta2, c.p, c.q, c.epsilon};
  f.beta3 = c.beta3;
  f.beta4 = c.beta4;
  f.p1 = c.p1;
  f.q1 = c.q1;
  f.lambda = c.lambda;
  f.psi_max = c.psi_max;
  f.boundary_layer = c.boundary_layer;
  f.tau_bar_d = c.tau_bar_d;
  f.tracking_epsilon = c.tracking_epsilon;
  LawSlot* s = beginLaw(law, Kind::Ftsmc);
  new (&s->object.ftsmc) FtsmcController(withFtsmcVariant(f, kVariants[c.variant]), toConeSet(*cones));
  s->magic = kLawMagic;
  return KEEPOUT_OK;
}

keepout_status keepout_law_init_kulumani_lee(keepout_law* law, const keepout_kulumani_lee_config* config,
                                             const keepout_cone_set* cones, char* error, std::size_t error_size) {
  if (!law || !config || !cones) return KEEPOUT_NULL_POINTER;
  const keepout_kulumani_lee_config& c = *config;
  FieldCheck check("keepout_kulumani_lee_config", error, error_size);
  check.inertia("inertia_B", c.inertia_B);
  check.vector("G", c.G, "finite with every component > 0", true);
  check.positive("kp", c.kp);
  check.positive("kv", c.kv);
  check.positive("alpha", c.alpha);
  check.positive("kd", c.kd);
  check.positive("c", c.c);
  check.flag("adaptive", c.adaptive);
  check.cones(*cones);
  if (!check.ok()) return invalid(law->opaque_.bytes);

  KulumaniLeeConfig k;
  k.inertia_B = toMat3(c.inertia_B);
  k.G = toVec3(c.G);
  k.kp = c.kp;
  k.kv = c.kv;
  k.alpha = c.alpha;
  k.kd = c.kd;
  k.c = c.c;
  k.adaptive = c.adaptive == 1;
  LawSlot* s = beginLaw(law, Kind::KulumaniLee);
  new (&s->object.kulumani_lee) KulumaniLeeController(k, toConeSet(*cones));
  s->magic = kLawMagic;
  return KEEPOUT_OK;
}

keepout_status keepout_law_init_geometric_pd(keepout_law* law, const keepout_geometric_pd_config* config,
                                             char* error, std::size_t error_size) {
  if (!law || !config) return KEEPOUT_NULL_POINTER;
  const keepout_geometric_pd_config& c = *config;
  FieldCheck check("keepout_geometric_pd_config", error, error_size);
  check.inertia("inertia_B", c.inertia_B);
  check.positive("kR", c.kR);
  check.positive("kW", c.kW);
  if (!check.ok()) return invalid(law->opaque_.bytes);

  GeometricPdConfig g;
  g.inertia_B = toMat3(c.inertia_B);
  g.kR = c.kR;
  g.kW = c.kW;
  LawSlot* s = beginLaw(law, Kind::GeometricPd);
  new (&s->object.geometric_pd) GeometricPdController(g);
  s->magic = kLawMagic;
  return KEEPOUT_OK;
}

keepout_status keepout_law_reset(keepout_law* law) {
  if (!law) return KEEPOUT_NULL_POINTER;
  LawSlot* s = slot(law);
  if (!s) return KEEPOUT_NOT_INITIALISED;
  switch (s->kind) {
    case Kind::Ftsmc: s->object.ftsmc.reset(); break;
    case Kind::KulumaniLee: s->object.kulumani_lee.reset(); break;
    case Kind::GeometricPd: s->object.geometric_pd.reset(); break;
  }
  return KEEPOUT_OK;
}

keepout_status keepout_law_update(keepout_law* law, const keepout_state* x, const keepout_reference* ref, double t,
                                  keepout_output* out) {
  if (!law || !x || !ref || !out) return KEEPOUT_NULL_POINTER;
  LawSlot* s = slot(law);
  if (!s) return KEEPOUT_NOT_INITIALISED;
  const AttitudeState state = toState(*x);
  const AttitudeReference reference = toReference(*ref);
  ControlOutput o;
  // The concrete (final) classes: no virtual dispatch on the flight path.
  switch (s->kind) {
    case Kind::Ftsmc: o = s->object.ftsmc.update(state, reference, t); break;
    case Kind::KulumaniLee: o = s->object.kulumani_lee.update(state, reference, t); break;
    case Kind::GeometricPd: o = s->object.geometric_pd.update(state, reference, t); break;
  }
  putDiagnostics(o, *out);
  return static_cast<keepout_status>(o.diag.status);
}

keepout_status keepout_law_internal_state(const keepout_law* law, double z[3]) {
  if (!law || !z) return KEEPOUT_NULL_POINTER;
  const LawSlot* s = slot(law);
  if (!s) return KEEPOUT_NOT_INITIALISED;
  if (s->kind != Kind::KulumaniLee) return KEEPOUT_WRONG_LAW;
  put(s->object.kulumani_lee.internalState(), z);
  return KEEPOUT_OK;
}

keepout_status keepout_law_set_internal_state(keepout_law* law, const double z[3]) {
  if (!law || !z) return KEEPOUT_NULL_POINTER;
  LawSlot* s = slot(law);
  if (!s) return KEEPOUT_NOT_INITIALISED;
  if (s->kind != Kind::KulumaniLee) return KEEPOUT_WRONG_LAW;
  const Vec3 v = toVec3(z);
  if (!v.allFinite()) return KEEPOUT_NON_FINITE;
  s->object.kulumani_lee.setInternalState(v);
  return KEEPOUT_OK;
}

keepout_status keepout_law_internal_state_rate(const keepout_law* law, const keepout_state* x, const double z[3],
                                               const keepout_reference* ref, double t, double z_dot[3]) {
  if (!law || !x || !z || !ref || !z_dot) return KEEPOUT_NULL_POINTER;
  const LawSlot* s = slot(law);
  if (!s) return KEEPOUT_NOT_INITIALISED;
  if (s->kind != Kind::KulumaniLee) return KEEPOUT_WRONG_LAW;
  const AttitudeState state = toState(*x);
  const AttitudeReference reference = toReference(*ref);
  const Vec3 zv = toVec3(z);
  if (!finiteInputs(state, reference, t) || !zv.allFinite()) {
    put(Vec3::Zero(), z_dot);
    return KEEPOUT_NON_FINITE;
  }
  put(s->object.kulumani_lee.internalStateRate(state, zv, reference, t), z_dot);
  return KEEPOUT_OK;
}

keepout_status keepout_ftsmc_smallest_lambda(keepout_law* law, const keepout_state* x, const keepout_reference* ref,
                                             double* lambda_smallest) {
  if (!law || !x || !ref || !lambda_smallest) return KEEPOUT_NULL_POINTER;
  LawSlot* s = slot(law);
  if (!s) return KEEPOUT_NOT_INITIALISED;
  if (s->kind != Kind::Ftsmc) return KEEPOUT_WRONG_LAW;
  return static_cast<keepout_status>(
      s->object.ftsmc.smallestLambda(toState(*x), toReference(*ref), *lambda_smallest));
}

keepout_status keepout_safety_filter_init(keepout_safety_filter* filter, const keepout_safety_config* config,
                                          const keepout_cone_set* cones, char* error, std::size_t error_size) {
  if (!filter || !config || !cones) return KEEPOUT_NULL_POINTER;
  const keepout_safety_config& c = *config;
  FieldCheck check("keepout_safety_config", error, error_size);
  check.inertia("inertia_B", c.inertia_B);
  check.vector("max_torque_B", c.max_torque_B, "finite with every component > 0", true);
  const double u_min = std::fmin(c.max_torque_B[0], std::fmin(c.max_torque_B[1], c.max_torque_B[2]));
  check.number("disturbance_bound", c.disturbance_bound, 0.0, u_min, false, true,
               "finite, >= 0 and < min_k max_torque_B[k] (the braking left after the worst disturbance)");
  check.flag("stored_momentum", c.stored_momentum);
  check.number("buffer_rad", c.buffer_rad, 0.0, std::numbers::pi, false, true, "in [0, pi)");
  check.positive("control_period", c.control_period);
  // alpha T <= 1 as SafetyFilter::make writes it, so the two never disagree by a rounding.
  check.holds("alpha", c.alpha, c.alpha > 0.0 && c.alpha * c.control_period <= 1.0, "in (0, 1/control_period]");
  check.cones(*cones);
  check.fixedAxes(*cones);
  if (!check.ok()) return invalid(filter->opaque_.bytes);

  SafetyConfig cfg;
  cfg.enabled = true;
  cfg.buffer_rad = c.buffer_rad;
  cfg.alpha = c.alpha;
  BrakingEnvelope env;
  env.max_torque_B = toVec3(c.max_torque_B);
  env.disturbance_bound = c.disturbance_bound;
  env.stored_momentum = c.stored_momentum == 1;
  clearMagic(filter->opaque_.bytes);
  // Every condition of SafetyFilter::make was checked above, in its own
  // arithmetic; its refusal is still reported, should the two ever part (an
  // eigenvalue at rounding distance from 0).
  const Result<SafetyFilter> made =
      SafetyFilter::make(cfg, toConeSet(*cones), toMat3(c.inertia_B), env, c.control_period);
  if (!made) {
    if (error && error_size > 0) std::snprintf(error, error_size, "keepout_safety_config: %s", made.error().message);
    return invalid(filter->opaque_.bytes);
  }
  new (filter->opaque_.bytes) FilterSlot{kFilterMagic, *made};
  return KEEPOUT_OK;
}

keepout_status keepout_safety_filter_apply(const keepout_safety_filter* filter, const keepout_state* x,
                                           const double tau_nom_B[3], double h_w, keepout_safety_step* out) {
  if (!filter || !x || !tau_nom_B || !out) return KEEPOUT_NULL_POINTER;
  const FilterSlot* s = slot(filter);
  if (!s) return KEEPOUT_NOT_INITIALISED;
  const AttitudeState state = toState(*x);
  const Vec3 tau = toVec3(tau_nom_B);
  if (!(state.R_NB.allFinite() && state.omega_BN_B.allFinite() && tau.allFinite() && std::isfinite(h_w))) {
    *out = keepout_safety_step{{0.0, 0.0, 0.0}, 0.0, -1, 0, 0, 0};
    return KEEPOUT_NON_FINITE;
  }
  if (!(h_w >= 0.0)) return KEEPOUT_INVALID_ARGUMENT;
  const SafetyStep step = s->filter.apply(state, tau, h_w);
  put(step.tau_B, out->tau_B);
  out->h_min = step.h_min;
  out->cone = step.cone;
  out->active = step.active ? 1 : 0;
  out->infeasible = step.infeasible ? 1 : 0;
  out->clipped = step.clipped ? 1 : 0;
  return KEEPOUT_OK;
}

}  // extern "C"
