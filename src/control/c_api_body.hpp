// The entry points of include/keepout/keepout.h, written once in keepout_real
// and compiled once per scalar: by c_api.cpp in double and by
// c_api_float.cpp in float (KEEPOUT_REAL_FLOAT, under which keepout.h gives
// every name its _f32 spelling). Include keepout.h first; this file is that
// translation unit's body, not a header to share.
//
// Each instance is the C++ law or filter itself (FtsmcLaw<R>,
// KulumaniLeeLaw<R>, GeometricPdLaw<R>, SafetyFilterT<R>), built by placement
// new in the caller's storage after a magic word that marks it initialised;
// nothing is allocated and nothing is global. In float, as a FloatController
// builds it, the law's config and cones are formed in double from the
// caller's values and rounded once (their cast<float>()).
//
// Every entry point is noexcept and none can throw: the configs are checked
// field by field first, and every C++ call below returns its refusal as a
// value (keepout::Result, Status, DomainStatus); no throw is left in core or
// control, and `make test` builds this file with -fno-exceptions
// (docs/c_api.md, "No exceptions").

#include <cstring>
#include <new>
#include <type_traits>

#include "c_api_check.hpp"
#include "keepout/control/ftsmc.hpp"
#include "keepout/control/gain_table.hpp"
#include "keepout/control/geometric_pd.hpp"
#include "keepout/control/kulumani_lee.hpp"
#include "keepout/control/law.hpp"
#include "keepout/control/safety_filter.hpp"

namespace keepout::capi {
namespace {

using R = keepout_real;
constexpr bool kFloat = std::is_same_v<R, float>;

static_assert(KEEPOUT_MAX_CONES == kMaxCones && KEEPOUT_MAX_SENSORS == kMaxSensors);
static_assert(KEEPOUT_OK == static_cast<int>(DomainStatus::Ok) &&
                  KEEPOUT_ANTIPODAL == static_cast<int>(DomainStatus::Antipodal) &&
                  KEEPOUT_INSIDE_CONE == static_cast<int>(DomainStatus::InsideCone) &&
                  KEEPOUT_PSI_MAX_REACHED == static_cast<int>(DomainStatus::PsiMaxReached) &&
                  KEEPOUT_NON_FINITE == static_cast<int>(DomainStatus::NonFinite),
              "keepout_status mirrors DomainStatus");

// The gain table's rows tile each C config after its non-scalar fields: a
// field in the struct and not in the table (or the reverse, or out of
// order) fails here.
template <std::size_t N>
constexpr bool tiles(const std::size_t (&offsets)[N], std::size_t first, std::size_t end) {
  for (std::size_t i = 0; i < N; ++i)
    if (offsets[i] != first + i * sizeof(R)) return false;
  return first + N * sizeof(R) == end;
}
#define KEEPOUT_FTSMC_OFFSET(c_field, cpp_member, domain, value) offsetof(keepout_ftsmc_config, c_field),
#define KEEPOUT_KL_OFFSET(c_field, cpp_member, domain) offsetof(keepout_kulumani_lee_config, c_field),
#define KEEPOUT_GPD_OFFSET(c_field, cpp_member, domain) offsetof(keepout_geometric_pd_config, c_field),
constexpr std::size_t kFtsmcOffsets[] = {KEEPOUT_FTSMC_GAINS(KEEPOUT_FTSMC_OFFSET)};
constexpr std::size_t kKulumaniLeeOffsets[] = {KEEPOUT_KULUMANI_LEE_GAINS(KEEPOUT_KL_OFFSET)};
constexpr std::size_t kGeometricPdOffsets[] = {KEEPOUT_GEOMETRIC_PD_GAINS(KEEPOUT_GPD_OFFSET)};
#undef KEEPOUT_FTSMC_OFFSET
#undef KEEPOUT_KL_OFFSET
#undef KEEPOUT_GPD_OFFSET
static_assert(tiles(kFtsmcOffsets, offsetof(keepout_ftsmc_config, inertia_B) + sizeof(R[3][3]),
                    sizeof(keepout_ftsmc_config)),
              "KEEPOUT_FTSMC_GAINS and keepout_ftsmc_config list the same gains in the same order");
static_assert(tiles(kKulumaniLeeOffsets, offsetof(keepout_kulumani_lee_config, G) + sizeof(R[3]),
                    offsetof(keepout_kulumani_lee_config, adaptive)),
              "KEEPOUT_KULUMANI_LEE_GAINS and keepout_kulumani_lee_config list the same gains in the same order");
static_assert(tiles(kGeometricPdOffsets, offsetof(keepout_geometric_pd_config, inertia_B) + sizeof(R[3][3]),
                    sizeof(keepout_geometric_pd_config)),
              "KEEPOUT_GEOMETRIC_PD_GAINS and keepout_geometric_pd_config list the same gains in the same order");

// The storage holds a live object of this scalar: "keepout" and l (law) or f
// (filter) in ASCII, upper case in float, so that storage filled by the
// other scalar's init is not taken for this one's.
constexpr std::uint64_t kLawMagic = kFloat ? 0x6b656570'6f75744cULL : 0x6b656570'6f75746cULL;
constexpr std::uint64_t kFilterMagic = kFloat ? 0x6b656570'6f757446ULL : 0x6b656570'6f757466ULL;

enum class Kind : std::uint32_t { Ftsmc = 1, KulumaniLee = 2, GeometricPd = 3 };

struct LawSlot {
  std::uint64_t magic = 0;
  Kind kind = Kind::Ftsmc;
  union Object {
    Object() {}
    // The laws hold no resource; an instance is dropped without a destructor.
    ~Object() {}
    // A slot lives where the caller's storage is: never copied or moved.
    Object(const Object&) = delete;
    Object& operator=(const Object&) = delete;
    Object(Object&&) = delete;
    Object& operator=(Object&&) = delete;
    FtsmcLaw<R> ftsmc;
    KulumaniLeeLaw<R> kulumani_lee;
    GeometricPdLaw<R> geometric_pd;
  } object;
};
struct FilterSlot {
  std::uint64_t magic = 0;
  SafetyFilterT<R> filter;
};
static_assert(sizeof(LawSlot) <= KEEPOUT_LAW_STORAGE_BYTES && alignof(LawSlot) <= alignof(keepout_law),
              "raise KEEPOUT_LAW_STORAGE_BYTES");
static_assert(sizeof(FilterSlot) <= KEEPOUT_FILTER_STORAGE_BYTES &&
                  alignof(FilterSlot) <= alignof(keepout_safety_filter),
              "raise KEEPOUT_FILTER_STORAGE_BYTES");

// The magic word is read by memcpy, so storage never initialised is read as
// bytes, not as an object that does not exist; nothing else of it is read.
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

Mat3T<R> toMat(const R a[3][3]) {
  Mat3T<R> m;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) m(i, j) = a[i][j];
  return m;
}
Vec3T<R> toVec(const R a[3]) { return Vec3T<R>(a[0], a[1], a[2]); }
void put(const Vec3T<R>& v, R out[3]) {
  for (int i = 0; i < 3; ++i) out[i] = v[i];
}
AttitudeStateT<R> toState(const keepout_state& x) { return {toMat(x.R_NB), toVec(x.omega_BN_B)}; }
AttitudeReferenceT<R> toReference(const keepout_reference& r) {
  return {toMat(r.R_ND), toVec(r.omega_DN_D), toVec(r.omega_dot_DN_D)};
}

// As the scenario loader builds it (docs/constraints.md), in double: sensor
// 0 first, then the others, then each constraint on its sensor. Every
// refusal was ruled out by FieldCheck::cones; one that still came would be
// reported, not thrown.
Result<ConeSet> toConeSet(const keepout_cone_set& c) {
  Result<ConeSet> set = ConeSet::withBoresight(toVec3(c.sensors_B[0]));
  for (int k = 1; set && k < c.sensor_count; ++k) {
    const Result<int> added = set->addSensor(toVec3(c.sensors_B[k]));
    if (!added) return added.error();
  }
  for (int i = 0; set && i < c.count; ++i) {
    const keepout_cone& z = c.cones[i];
    const double half = static_cast<double>(z.half_angle_rad);
    Result<Cone> cone = z.kind == KEEPOUT_KEEP_IN ? Cone::keepIn(toVec3(z.axis_N), half)
                                                  : Cone::fromAxisAngle(toVec3(z.axis_N), half);
    if (!cone) return cone.error();
    cone->axis_rate = toVec3(z.axis_rate_N);
    const Status s = set->add(*cone, z.sensor);
    if (!s) return s.error();
  }
  return set;
}

// Every field of count motions, and t, as FieldCheck::cones checks a cone.
void checkMotions(FieldCheck& check, const keepout_cone_motion* motions, std::int32_t count, std::int32_t law_count,
                  R t) {
  check.within({"count"}, count, law_count < 0 ? 0 : law_count, law_count < 0 ? kMaxCones : law_count,
               law_count < 0 ? "in 0 .. KEEPOUT_MAX_CONES (16)" : "the law's constraint count");
  check.holds({"t"}, static_cast<double>(t), true, "finite");
  for (int i = 0; check.ok() && i < count; ++i) {
    const keepout_cone_motion& m = motions[i];
    check.vector({"motions", i, ".axis_N"}, toVec3(m.axis_N), "finite and non-zero", false);
    check.finiteVector({"motions", i, ".axis_rate_N"}, toVec3(m.axis_rate_N));
    check.finiteVector({"motions", i, ".axis_rate_dot_N"}, toVec3(m.axis_rate_dot_N));
    check.number({"motions", i, ".half_angle_rad"}, static_cast<double>(m.half_angle_rad),
                 limits::kMinHalfAngleDeg * std::numbers::pi / 180.0, std::numbers::pi, false, true,
                 "in [1e-3 deg, pi) (limits.hpp, kMinHalfAngleDeg)");
    check.holds({"motions", i, ".half_angle_rate"}, static_cast<double>(m.half_angle_rate), true, "finite");
    check.holds({"motions", i, ".half_angle_accel"}, static_cast<double>(m.half_angle_accel), true, "finite");
  }
}

// The law's set with each constraint where motions put it, formed in double
// and rounded once, as a FloatController's setCones rounds a double set.
// The motions were checked: a refusal that still came is reported.
template <typename Law>
keepout_status setLawCones(Law& law, const keepout_cone_motion* motions, R t, char* error, std::size_t size) {
  ConeSet set = law.cones().template cast<double>();
  for (int i = 0; i < set.size(); ++i) {
    const keepout_cone_motion& m = motions[i];
    ConeMotion cm;
    cm.axis = toVec3(m.axis_N);
    cm.axis_rate = toVec3(m.axis_rate_N);
    cm.axis_rate_dot = toVec3(m.axis_rate_dot_N);
    cm.half_angle = static_cast<double>(m.half_angle_rad);
    cm.half_angle_rate = static_cast<double>(m.half_angle_rate);
    cm.half_angle_accel = static_cast<double>(m.half_angle_accel);
    const Status s = set.setMotion(i, cm);
    if (!s) {
      MessageBuffer(error, size).text("keepout_cone_motion: ").text(s.error().message);
      return KEEPOUT_INVALID_ARGUMENT;
    }
  }
  const Status s = law.setCones(set.cast<R>(), t);
  if (!s) {
    MessageBuffer(error, size).text("keepout_cone_motion: ").text(s.error().message);
    return KEEPOUT_INVALID_ARGUMENT;
  }
  return KEEPOUT_OK;
}

void putDiagnostics(const ControlOutputT<R>& o, keepout_output& out) {
  put(o.tau_B, out.tau_B);
  const ControlDiagnosticsT<R>& d = o.diag;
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

keepout_status invalid(unsigned char* bytes) {
  clearMagic(bytes);
  return KEEPOUT_INVALID_ARGUMENT;
}

// A refusal of the C++ side after the field checks (which rule each one
// out): its reason in the caller's buffer, the storage left uninitialised.
keepout_status refused(const char* type, const Error& e, unsigned char* storage, char* error, std::size_t size) {
  MessageBuffer(error, size).text(type).text(": ").text(e.message);
  return invalid(storage);
}

// Builds the law in its slot, from its constructor's arguments, and resets
// it; the magic word is set last, once the object exists.
template <typename Law, typename... Args>
keepout_status emplaceLaw(keepout_law* law, Kind kind, Law LawSlot::Object::*member, const Args&... args) {
  clearMagic(law->opaque_.bytes);
  LawSlot* s = new (law->opaque_.bytes) LawSlot;
  s->magic = 0;
  s->kind = kind;
  Law* l = new (&(s->object.*member)) Law(args...);
  l->reset();
  s->magic = kLawMagic;
  return KEEPOUT_OK;
}

void checkGains(FieldCheck& check, const keepout_ftsmc_config& c) {
#define KEEPOUT_CHECK(c_field, cpp_member, domain, value) check.gain({#c_field}, c.c_field, GainDomain::domain);
  KEEPOUT_FTSMC_GAINS(KEEPOUT_CHECK)
#undef KEEPOUT_CHECK
}

FtsmcConfig toConfig(const keepout_ftsmc_config& c) {
  constexpr LawKind kVariants[] = {LawKind::Ftsmc, LawKind::FtsmcUnconstrained, LawKind::FtsmcTracking};
  FtsmcConfig f;
  f.inertia_B = toMat3(c.inertia_B);
#define KEEPOUT_COPY(c_field, cpp_member, domain, value) f.cpp_member = static_cast<double>(c.c_field);
  KEEPOUT_FTSMC_GAINS(KEEPOUT_COPY)
#undef KEEPOUT_COPY
  return withFtsmcVariant(f, kVariants[c.variant]);
}

KulumaniLeeConfig toConfig(const keepout_kulumani_lee_config& c) {
  KulumaniLeeConfig k;
  k.inertia_B = toMat3(c.inertia_B);
  k.G = toVec3(c.G);
#define KEEPOUT_COPY(c_field, cpp_member, domain) k.cpp_member = static_cast<double>(c.c_field);
  KEEPOUT_KULUMANI_LEE_GAINS(KEEPOUT_COPY)
#undef KEEPOUT_COPY
  k.adaptive = c.adaptive == 1;
  return k;
}

GeometricPdConfig toConfig(const keepout_geometric_pd_config& c) {
  GeometricPdConfig g;
  g.inertia_B = toMat3(c.inertia_B);
#define KEEPOUT_COPY(c_field, cpp_member, domain) g.cpp_member = static_cast<double>(c.c_field);
  KEEPOUT_GEOMETRIC_PD_GAINS(KEEPOUT_COPY)
#undef KEEPOUT_COPY
  return g;
}

}  // namespace
}  // namespace keepout::capi

using namespace keepout;
using namespace keepout::capi;

extern "C" {

void keepout_ftsmc_config_default(keepout_ftsmc_config* config) noexcept {
  if (!config) return;
  const FtsmcConfigT<R> d;
  keepout_ftsmc_config& c = *config;
  c.variant = KEEPOUT_FTSMC;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) c.inertia_B[i][j] = d.inertia_B(i, j);
#define KEEPOUT_DEFAULT(c_field, cpp_member, domain, value) c.c_field = d.cpp_member;
  KEEPOUT_FTSMC_GAINS(KEEPOUT_DEFAULT)
#undef KEEPOUT_DEFAULT
}

keepout_status keepout_kulumani_lee_config_default(keepout_kulumani_lee_config* config) noexcept {
  if (!config) return KEEPOUT_NULL_POINTER;
  FieldCheck check("keepout_kulumani_lee_config", nullptr, 0);
  check.inertia({"inertia_B"}, toMat3(config->inertia_B));
  if (!check.ok()) return KEEPOUT_INVALID_ARGUMENT;
  // Formed in double from the inertia and rounded once, as the config a
  // float law runs (cast<float>()).
  const KulumaniLeeConfigT<R> d = defaultKulumaniLeeConfig(toMat3(config->inertia_B)).cast<R>();
  put(d.G, config->G);
#define KEEPOUT_DEFAULT(c_field, cpp_member, domain) config->c_field = d.cpp_member;
  KEEPOUT_KULUMANI_LEE_GAINS(KEEPOUT_DEFAULT)
#undef KEEPOUT_DEFAULT
  config->adaptive = d.adaptive ? 1 : 0;
  return KEEPOUT_OK;
}

keepout_status keepout_geometric_pd_config_default(keepout_geometric_pd_config* config) noexcept {
  if (!config) return KEEPOUT_NULL_POINTER;
  FieldCheck check("keepout_geometric_pd_config", nullptr, 0);
  check.inertia({"inertia_B"}, toMat3(config->inertia_B));
  if (!check.ok()) return KEEPOUT_INVALID_ARGUMENT;
  const GeometricPdConfigT<R> d = defaultGeometricPdConfig(toMat3(config->inertia_B)).cast<R>();
#define KEEPOUT_DEFAULT(c_field, cpp_member, domain) config->c_field = d.cpp_member;
  KEEPOUT_GEOMETRIC_PD_GAINS(KEEPOUT_DEFAULT)
#undef KEEPOUT_DEFAULT
  return KEEPOUT_OK;
}

keepout_status keepout_law_init_ftsmc(keepout_law* law, const keepout_ftsmc_config* config,
                                      const keepout_cone_set* cones, char* error, std::size_t error_size) noexcept {
  if (!law || !config || !cones) return KEEPOUT_NULL_POINTER;
  const keepout_ftsmc_config& c = *config;
  FieldCheck check("keepout_ftsmc_config", error, error_size);
  check.within({"variant"}, c.variant, 0, 2,
               "KEEPOUT_FTSMC (0), KEEPOUT_FTSMC_UNCONSTRAINED (1) or KEEPOUT_FTSMC_TRACKING (2)");
  check.inertia({"inertia_B"}, toMat3(c.inertia_B));
  checkGains(check, c);
  check.cones(*cones);
  if (!check.ok()) return invalid(law->opaque_.bytes);
  const Result<ConeSet> set = toConeSet(*cones);
  if (!set) return refused("keepout_cone_set", set.error(), law->opaque_.bytes, error, error_size);
  return emplaceLaw(law, Kind::Ftsmc, &LawSlot::Object::ftsmc, toConfig(c).cast<R>(), set->cast<R>());
}

keepout_status keepout_law_init_kulumani_lee(keepout_law* law, const keepout_kulumani_lee_config* config,
                                             const keepout_cone_set* cones, char* error,
                                             std::size_t error_size) noexcept {
  if (!law || !config || !cones) return KEEPOUT_NULL_POINTER;
  const keepout_kulumani_lee_config& c = *config;
  FieldCheck check("keepout_kulumani_lee_config", error, error_size);
  check.inertia({"inertia_B"}, toMat3(c.inertia_B));
  check.vector({"G"}, toVec3(c.G), "finite with every component > 0", true);
#define KEEPOUT_CHECK(c_field, cpp_member, domain) check.gain({#c_field}, c.c_field, GainDomain::domain);
  KEEPOUT_KULUMANI_LEE_GAINS(KEEPOUT_CHECK)
#undef KEEPOUT_CHECK
  check.flag({"adaptive"}, c.adaptive);
  check.cones(*cones);
  if (!check.ok()) return invalid(law->opaque_.bytes);
  const Result<ConeSet> set = toConeSet(*cones);
  if (!set) return refused("keepout_cone_set", set.error(), law->opaque_.bytes, error, error_size);
  return emplaceLaw(law, Kind::KulumaniLee, &LawSlot::Object::kulumani_lee, toConfig(c).cast<R>(), set->cast<R>());
}

keepout_status keepout_law_init_geometric_pd(keepout_law* law, const keepout_geometric_pd_config* config,
                                             char* error, std::size_t error_size) noexcept {
  if (!law || !config) return KEEPOUT_NULL_POINTER;
  const keepout_geometric_pd_config& c = *config;
  FieldCheck check("keepout_geometric_pd_config", error, error_size);
  check.inertia({"inertia_B"}, toMat3(c.inertia_B));
#define KEEPOUT_CHECK(c_field, cpp_member, domain) check.gain({#c_field}, c.c_field, GainDomain::domain);
  KEEPOUT_GEOMETRIC_PD_GAINS(KEEPOUT_CHECK)
#undef KEEPOUT_CHECK
  if (!check.ok()) return invalid(law->opaque_.bytes);
  return emplaceLaw(law, Kind::GeometricPd, &LawSlot::Object::geometric_pd, toConfig(c).cast<R>());
}

keepout_status keepout_law_reset(keepout_law* law) noexcept {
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

keepout_status keepout_law_update(keepout_law* law, const keepout_state* x, const keepout_reference* ref, R t,
                                  keepout_output* out) noexcept {
  if (!law || !x || !ref || !out) return KEEPOUT_NULL_POINTER;
  LawSlot* s = slot(law);
  if (!s) return KEEPOUT_NOT_INITIALISED;
  const AttitudeStateT<R> state = toState(*x);
  const AttitudeReferenceT<R> reference = toReference(*ref);
  ControlOutputT<R> o;
  switch (s->kind) {
    case Kind::Ftsmc: o = s->object.ftsmc.update(state, reference, t); break;
    case Kind::KulumaniLee: o = s->object.kulumani_lee.update(state, reference, t); break;
    case Kind::GeometricPd: o = s->object.geometric_pd.update(state, reference, t); break;
  }
  putDiagnostics(o, *out);
  return static_cast<keepout_status>(o.diag.status);
}

keepout_status keepout_law_set_cones(keepout_law* law, const keepout_cone_motion* motions, std::int32_t count, R t,
                                     char* error, std::size_t error_size) noexcept {
  if (!law || (!motions && count != 0)) return KEEPOUT_NULL_POINTER;
  LawSlot* s = slot(law);
  if (!s) return KEEPOUT_NOT_INITIALISED;
  const int law_count = s->kind == Kind::Ftsmc         ? s->object.ftsmc.cones().size()
                        : s->kind == Kind::KulumaniLee ? s->object.kulumani_lee.cones().size()
                                                       : -1;  // geometric-pd: any count
  FieldCheck check("keepout_cone_motion", error, error_size);
  checkMotions(check, motions, count, law_count, t);
  if (!check.ok()) return KEEPOUT_INVALID_ARGUMENT;
  switch (s->kind) {
    case Kind::Ftsmc: return setLawCones(s->object.ftsmc, motions, t, error, error_size);
    case Kind::KulumaniLee: return setLawCones(s->object.kulumani_lee, motions, t, error, error_size);
    case Kind::GeometricPd: break;
  }
  return KEEPOUT_OK;
}

keepout_status keepout_law_internal_state(const keepout_law* law, R z[3]) noexcept {
  if (!law || !z) return KEEPOUT_NULL_POINTER;
  const LawSlot* s = slot(law);
  if (!s) return KEEPOUT_NOT_INITIALISED;
  if (s->kind != Kind::KulumaniLee) return KEEPOUT_WRONG_LAW;
  put(s->object.kulumani_lee.internalState(), z);
  return KEEPOUT_OK;
}

keepout_status keepout_law_set_internal_state(keepout_law* law, const R z[3]) noexcept {
  if (!law || !z) return KEEPOUT_NULL_POINTER;
  LawSlot* s = slot(law);
  if (!s) return KEEPOUT_NOT_INITIALISED;
  if (s->kind != Kind::KulumaniLee) return KEEPOUT_WRONG_LAW;
  const Vec3T<R> v = toVec(z);
  if (!v.allFinite()) return KEEPOUT_NON_FINITE;
  s->object.kulumani_lee.setInternalState(v);
  return KEEPOUT_OK;
}

keepout_status keepout_law_internal_state_rate(const keepout_law* law, const keepout_state* x, const R z[3],
                                               const keepout_reference* ref, R t, R z_dot[3]) noexcept {
  if (!law || !x || !z || !ref || !z_dot) return KEEPOUT_NULL_POINTER;
  const LawSlot* s = slot(law);
  if (!s) return KEEPOUT_NOT_INITIALISED;
  if (s->kind != Kind::KulumaniLee) return KEEPOUT_WRONG_LAW;
  const AttitudeStateT<R> state = toState(*x);
  const AttitudeReferenceT<R> reference = toReference(*ref);
  if (!finiteInputs(state, reference, t) || !toVec(z).allFinite()) {
    put(Vec3T<R>::Zero(), z_dot);
    return KEEPOUT_NON_FINITE;
  }
  // The rate does not depend on z itself (kulumani_lee.hpp): z is checked, as the C++ interface takes it.
  put(s->object.kulumani_lee.internalStateRate(state, reference, t), z_dot);
  return KEEPOUT_OK;
}

keepout_status keepout_ftsmc_smallest_lambda(keepout_law* law, const keepout_state* x, const keepout_reference* ref,
                                             R* lambda_smallest) noexcept {
  if (!law || !x || !ref || !lambda_smallest) return KEEPOUT_NULL_POINTER;
  LawSlot* s = slot(law);
  if (!s) return KEEPOUT_NOT_INITIALISED;
  if (s->kind != Kind::Ftsmc) return KEEPOUT_WRONG_LAW;
  return static_cast<keepout_status>(
      s->object.ftsmc.smallestLambda(toState(*x), toReference(*ref), *lambda_smallest));
}

keepout_status keepout_safety_filter_init(keepout_safety_filter* filter, const keepout_safety_config* config,
                                          const keepout_cone_set* cones, char* error,
                                          std::size_t error_size) noexcept {
  if (!filter || !config || !cones) return KEEPOUT_NULL_POINTER;
  const keepout_safety_config& c = *config;
  const double period = c.control_period, alpha = c.alpha;
  FieldCheck check("keepout_safety_config", error, error_size);
  check.inertia({"inertia_B"}, toMat3(c.inertia_B));
  const Vec3 box = toVec3(c.max_torque_B);
  check.vector({"max_torque_B"}, box, "finite with every component > 0", true);
  check.number({"disturbance_bound"}, c.disturbance_bound, 0.0, box.minCoeff(), false, true,
               "finite, >= 0 and < min_k max_torque_B[k] (the braking left after the worst disturbance)");
  check.flag({"stored_momentum"}, c.stored_momentum);
  check.number({"buffer_rad"}, c.buffer_rad, 0.0, std::numbers::pi, false, true, "in [0, pi)");
  check.positive({"control_period"}, period);
  // alpha T <= 1 as SafetyFilterT::make writes it, so the two never disagree by a rounding.
  check.holds({"alpha"}, alpha, alpha > 0.0 && alpha * period <= 1.0, "in (0, 1/control_period]");
  check.cones(*cones);
  check.fixedAxes(*cones);
  if (!check.ok()) return invalid(filter->opaque_.bytes);
  const Result<ConeSet> set = toConeSet(*cones);
  if (!set) return refused("keepout_cone_set", set.error(), filter->opaque_.bytes, error, error_size);

  SafetyConfig cfg;
  cfg.enabled = true;
  cfg.buffer_rad = c.buffer_rad;
  cfg.alpha = alpha;
  BrakingEnvelope env;
  env.max_torque_B = box;
  env.disturbance_bound = c.disturbance_bound;
  env.stored_momentum = c.stored_momentum == 1;
  clearMagic(filter->opaque_.bytes);
  // Every condition of make was checked above, in its own arithmetic; a
  // refusal that still came (an eigenvalue at rounding distance from 0) is
  // reported in its words.
  const Result<SafetyFilterT<R>> made = SafetyFilterT<R>::make(cfg, *set, toMat3(c.inertia_B), env, period);
  if (!made) return refused("keepout_safety_config", made.error(), filter->opaque_.bytes, error, error_size);
  new (filter->opaque_.bytes) FilterSlot{kFilterMagic, *made};
  return KEEPOUT_OK;
}

keepout_status keepout_safety_filter_apply(const keepout_safety_filter* filter, const keepout_state* x,
                                           const R tau_nom_B[3], R h_w, keepout_safety_step* out) noexcept {
  if (!filter || !x || !tau_nom_B || !out) return KEEPOUT_NULL_POINTER;
  const FilterSlot* s = slot(filter);
  if (!s) return KEEPOUT_NOT_INITIALISED;
  const AttitudeStateT<R> state = toState(*x);
  const Vec3T<R> tau = toVec(tau_nom_B);
  if (!(state.R_NB.allFinite() && state.omega_BN_B.allFinite() && tau.allFinite() && std::isfinite(h_w))) {
    *out = keepout_safety_step{{R(0), R(0), R(0)}, R(0), -1, 0, 0, 0};
    return KEEPOUT_NON_FINITE;
  }
  if (!(h_w >= R(0))) return KEEPOUT_INVALID_ARGUMENT;
  const SafetyStepT<R> step = s->filter.apply(state, tau, h_w);
  put(step.tau_B, out->tau_B);
  out->h_min = step.h_min;
  out->cone = step.cone;
  out->active = step.active ? 1 : 0;
  out->infeasible = step.infeasible ? 1 : 0;
  out->clipped = step.clipped ? 1 : 0;
  return KEEPOUT_OK;
}

}  // extern "C"
