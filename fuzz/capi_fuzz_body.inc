// The C interface's fuzz harness for one scalar (keepout.h in keepout_real):
// included by fuzz_capi.cpp (double) and fuzz_capi_float.cpp (float, the
// _f32 names), each defining KEEPOUT_FUZZ_RUN, the function that runs one
// input. Each input is a sequence of calls, in any order, on a few
// caller-owned instances: inits with random configs and cone sets (mostly
// near the defaults, with NaN, infinity, huge, negative and subnormal
// values mixed in), updates at random states (rotations, and matrices that
// are not), the internal state, the smallest lambda, the filter, NULL
// pointers, and storage overwritten with garbage.
//
// The contract asserted (a violation aborts: a finding):
//   - every status is one of keepout_status's values, and the misuse ones
//     (16 and up) leave every output unwritten;
//   - an init succeeds or refuses with a one-line, NUL-terminated message
//     that names the struct, and a refused init leaves the storage
//     uninitialised: every later call on it says KEEPOUT_NOT_INITIALISED;
//   - an update's status is its output's; Ok comes with a finite torque, any
//     other status with a zero torque; never a NaN;
//   - the filter's torque is finite and in the box when Ok, zero when
//     KEEPOUT_NON_FINITE; the internal state reads back what was set;
//   - no touching of uninitialised storage: while an instance is not
//     initialised, all of its storage but the magic word is poisoned for
//     AddressSanitizer, so any other read or write of it is a report.

namespace {

using R = keepout_real;

[[noreturn]] void violated(const char* what) {
  // cppcheck-suppress duplicateExpression ; R is float or double by the build: the line serves both
  std::fprintf(stderr, "fuzz_capi (%s): contract violated: %s\n", sizeof(R) == sizeof(float) ? "float" : "double",
               what);
  std::abort();
}
void expect(bool ok, const char* what) {
  if (!ok) violated(what);
}

bool isStatus(int s) { return (s >= 0 && s <= 4) || (s >= 16 && s <= 19); }
bool isMisuse(int s) { return s >= 16; }

// v in the scalar: beyond its range, the infinity IEEE rounding gives (a
// double -> float conversion out of range is undefined in C++).
R toReal(double v) {
  const double top = static_cast<double>(std::numeric_limits<R>::max());
  if (v > top) return std::numeric_limits<R>::infinity();
  if (v < -top) return -std::numeric_limits<R>::infinity();
  return static_cast<R>(v);
}

// A number for the C interface: often ordinary, sometimes special.
R number(FuzzedDataProvider& in, double lo, double hi) {
  static const double kSpecial[] = {0.0, -0.0, 1.0, -1.0, NAN, -NAN, INFINITY, -INFINITY, 1e300, -1e300, 1e-300,
                                    5e-324, 1.7976931348623157e308, 3.4e38, 1e30, -1e30, 1e-30, 1.4e-45, 0.5, 2.0};
  switch (in.ConsumeIntegralInRange<int>(0, 7)) {
    case 0: return toReal(in.PickValueInArray(kSpecial));
    case 1: return toReal(in.ConsumeFloatingPoint<double>());
    default: return toReal(in.ConsumeFloatingPointInRange<double>(lo, hi));
  }
}

void vector(FuzzedDataProvider& in, R v[3], double lo, double hi) {
  for (int i = 0; i < 3; ++i) v[i] = number(in, lo, hi);
}

// A rotation from a quaternion (or, one time in four, any matrix).
void rotation(FuzzedDataProvider& in, R m[3][3]) {
  if (in.ConsumeIntegralInRange<int>(0, 3) == 0) {
    for (int i = 0; i < 3; ++i) vector(in, m[i], -1.5, 1.5);
    return;
  }
  double q[4], n = 0.0;
  for (double& c : q) {
    c = in.ConsumeFloatingPointInRange<double>(-1.0, 1.0);
    n += c * c;
  }
  if (!(n > 1e-12)) q[0] = n = 1.0;
  n = std::sqrt(n);
  const double w = q[0] / n, x = q[1] / n, y = q[2] / n, z = q[3] / n;
  const double r[3][3] = {{1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)},
                          {2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)},
                          {2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)}};
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) m[i][j] = static_cast<R>(r[i][j]);
}

void inertia(FuzzedDataProvider& in, R J[3][3]) {
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) J[i][j] = i == j ? static_cast<R>(in.ConsumeFloatingPointInRange<double>(1.0, 500.0)) : R(0);
  if (in.ConsumeBool()) J[0][1] = J[1][0] = number(in, -5.0, 5.0);
  if (in.ConsumeIntegralInRange<int>(0, 7) == 0) J[in.ConsumeIntegralInRange<int>(0, 2)][in.ConsumeIntegralInRange<int>(0, 2)] = number(in, -10.0, 10.0);
}

keepout_cone_set cones(FuzzedDataProvider& in) {
  keepout_cone_set c{};
  c.sensor_count = in.ConsumeIntegralInRange<int>(0, 4) == 0 ? in.ConsumeIntegral<std::int32_t>()
                                                             : in.ConsumeIntegralInRange<std::int32_t>(1, KEEPOUT_MAX_SENSORS);
  c.count = in.ConsumeIntegralInRange<int>(0, 6) == 0 ? in.ConsumeIntegral<std::int32_t>()
                                                      : in.ConsumeIntegralInRange<std::int32_t>(0, 4);
  for (int k = 0; k < KEEPOUT_MAX_SENSORS; ++k) vector(in, c.sensors_B[k], -1.0, 1.0);
  for (int i = 0; i < KEEPOUT_MAX_CONES && i < 5; ++i) {
    keepout_cone& z = c.cones[i];
    vector(in, z.axis_N, -1.0, 1.0);
    z.half_angle_rad = number(in, 0.0, 1.5);
    z.kind = in.ConsumeIntegralInRange<std::int32_t>(-1, 2);
    z.sensor = in.ConsumeIntegralInRange<std::int32_t>(-1, 3);
    if (in.ConsumeBool()) vector(in, z.axis_rate_N, -0.1, 0.1);
  }
  return c;
}

// One instance and what the harness knows of it.
template <typename Storage>
struct Instance {
  Storage storage;
  bool live = false;
  int kind = -1;          // 0 ftsmc, 1 kulumani-lee, 2 geometric-pd; the filter: 0
  R z[3] = {0, 0, 0};     // kulumani-lee's internal state, as last set
  R box[3] = {0, 0, 0};   // the filter's torque box [N*m]

  // All but the magic word (the first 8 bytes, which every call reads) is
  // off limits while the instance holds no object.
  void guard() {
    if (!live) ASAN_POISON_MEMORY_REGION(storage.opaque_.bytes + 8, sizeof storage.opaque_.bytes - 8);
  }
  void open() { ASAN_UNPOISON_MEMORY_REGION(storage.opaque_.bytes, sizeof storage.opaque_.bytes); }
};

struct Pool {
  Instance<keepout_law> laws[2];
  Instance<keepout_safety_filter> filters[1];
};

// The error buffer: a random size (0: no buffer, NULL), filled with garbage first.
struct ErrorBuffer {
  char text[300];
  std::size_t size;
  explicit ErrorBuffer(FuzzedDataProvider& in) : size(in.ConsumeIntegralInRange<std::size_t>(0, sizeof text)) {
    std::memset(text, 'x', sizeof text);
  }
  char* pointer() { return size > 0 ? text : nullptr; }
  // Nothing written past size; a refusal's message one line, NUL-terminated, naming the struct.
  void check(int s) const {
    expect(isStatus(s), "an init's status is a keepout_status");
    for (std::size_t i = size; i < sizeof text; ++i) expect(text[i] == 'x', "nothing written past the buffer's size");
    if (s != KEEPOUT_INVALID_ARGUMENT || size == 0) return;
    expect(std::memchr(text, '\0', size) != nullptr, "the message is NUL-terminated within its buffer");
    expect(std::strchr(text, '\n') == nullptr, "the message is one line");
    expect(std::strncmp(text, "keepout_", std::min<std::size_t>(8, size - 1)) == 0, "the message names the struct");
  }
};

template <typename Config, typename Init>
void initLaw(Instance<keepout_law>& l, int kind, const Config& cfg, Init init, FuzzedDataProvider& in) {
  ErrorBuffer e(in);
  l.open();
  const int s = init(&l.storage, &cfg, e.pointer(), e.size);
  e.check(s);
  expect(s == KEEPOUT_OK || s == KEEPOUT_INVALID_ARGUMENT, "an init with every pointer set: ok or invalid_argument");
  l.live = s == KEEPOUT_OK;
  l.kind = l.live ? kind : -1;
  for (R& v : l.z) v = R(0);
  l.guard();
}

void initFtsmc(Instance<keepout_law>& l, FuzzedDataProvider& in) {
  keepout_ftsmc_config c;
  keepout_ftsmc_config_default(&c);
  inertia(in, c.inertia_B);
  c.variant = in.ConsumeIntegralInRange<std::int32_t>(-1, 3);
  R* gains[] = {&c.alpha, &c.beta1, &c.beta2, &c.p, &c.q, &c.epsilon, &c.beta3, &c.beta4,
                &c.p1, &c.q1, &c.lambda, &c.psi_max, &c.boundary_layer, &c.tau_bar_d, &c.tracking_epsilon};
  for (int n = in.ConsumeIntegralInRange<int>(0, 3); n > 0; --n) *in.PickValueInArray(gains) = number(in, 0.0, 3.0);
  const keepout_cone_set k = cones(in);
  initLaw(l, 0, c, [&](keepout_law* law, const keepout_ftsmc_config* cfg, char* e, std::size_t n) {
    return keepout_law_init_ftsmc(law, cfg, &k, e, n);
  }, in);
}

void initKulumaniLee(Instance<keepout_law>& l, FuzzedDataProvider& in) {
  keepout_kulumani_lee_config c{};
  inertia(in, c.inertia_B);
  const int d = keepout_kulumani_lee_config_default(&c);
  expect(d == KEEPOUT_OK || d == KEEPOUT_INVALID_ARGUMENT, "a baseline default: ok or invalid_argument");
  if (d != KEEPOUT_OK || in.ConsumeBool()) vector(in, c.G, 0.0, 2.0), c.kp = number(in, 0.0, 5.0), c.kd = number(in, 0.0, 5.0);
  c.adaptive = in.ConsumeIntegralInRange<std::int32_t>(-1, 2);
  const keepout_cone_set k = cones(in);
  initLaw(l, 1, c, [&](keepout_law* law, const keepout_kulumani_lee_config* cfg, char* e, std::size_t n) {
    return keepout_law_init_kulumani_lee(law, cfg, &k, e, n);
  }, in);
}

void initGeometricPd(Instance<keepout_law>& l, FuzzedDataProvider& in) {
  keepout_geometric_pd_config c{};
  inertia(in, c.inertia_B);
  if (keepout_geometric_pd_config_default(&c) != KEEPOUT_OK || in.ConsumeBool())
    c.kR = number(in, 0.0, 10.0), c.kW = number(in, 0.0, 100.0);
  initLaw(l, 2, c, [](keepout_law* law, const keepout_geometric_pd_config* cfg, char* e, std::size_t n) {
    return keepout_law_init_geometric_pd(law, cfg, e, n);
  }, in);
}

void initFilter(Instance<keepout_safety_filter>& f, FuzzedDataProvider& in) {
  keepout_safety_config c{};
  inertia(in, c.inertia_B);
  vector(in, c.max_torque_B, 0.1, 2.0);
  c.disturbance_bound = number(in, 0.0, 0.1);
  c.stored_momentum = in.ConsumeIntegralInRange<std::int32_t>(-1, 2);
  c.buffer_rad = number(in, 0.0, 0.1);
  c.control_period = number(in, 0.001, 0.1);
  c.alpha = number(in, 0.1, 10.0);
  keepout_cone_set k = cones(in);
  if (in.ConsumeBool())
    for (keepout_cone& z : k.cones) z.axis_rate_N[0] = z.axis_rate_N[1] = z.axis_rate_N[2] = R(0);
  ErrorBuffer e(in);
  f.open();
  const int s = keepout_safety_filter_init(&f.storage, &c, &k, e.pointer(), e.size);
  e.check(s);
  expect(s == KEEPOUT_OK || s == KEEPOUT_INVALID_ARGUMENT, "the filter's init: ok or invalid_argument");
  f.live = s == KEEPOUT_OK;
  for (int i = 0; i < 3; ++i) f.box[i] = c.max_torque_B[i];
  f.guard();
}

void state(FuzzedDataProvider& in, keepout_state& x, keepout_reference& ref, R& t) {
  rotation(in, x.R_NB);
  vector(in, x.omega_BN_B, -1.0, 1.0);
  rotation(in, ref.R_ND);
  vector(in, ref.omega_DN_D, -0.1, 0.1);
  vector(in, ref.omega_dot_DN_D, -0.01, 0.01);
  t = number(in, 0.0, 1000.0);
}

template <typename T>
bool untouched(const T& a, const T& b) {
  return std::memcmp(&a, &b, sizeof a) == 0;
}

bool finite3(const R v[3]) { return std::isfinite(v[0]) && std::isfinite(v[1]) && std::isfinite(v[2]); }
bool zero3(const R v[3]) { return v[0] == R(0) && v[1] == R(0) && v[2] == R(0); }

void update(Instance<keepout_law>& l, FuzzedDataProvider& in) {
  keepout_state x;
  keepout_reference ref;
  R t;
  state(in, x, ref, t);
  keepout_output out, before;
  std::memset(&out, 0xa5, sizeof out);
  before = out;
  const int s = keepout_law_update(&l.storage, &x, &ref, t, &out);
  expect(isStatus(s), "update's status is a keepout_status");
  if (!l.live) return expect(s == KEEPOUT_NOT_INITIALISED && untouched(out, before), "update of no law");
  expect(!isMisuse(s) && s == out.diag.status, "update's status is its output's");
  if (s == KEEPOUT_OK) expect(finite3(out.tau_B), "ok: a finite torque");
  else expect(zero3(out.tau_B), "outside the domain: a zero torque");
}

void internalState(Instance<keepout_law>& l, FuzzedDataProvider& in) {
  R z[3], got[3] = {R(7), R(7), R(7)}, z_dot[3] = {R(7), R(7), R(7)};
  vector(in, z, -1.0, 1.0);
  const int set = keepout_law_set_internal_state(&l.storage, z);
  const int get = keepout_law_internal_state(&l.storage, got);
  keepout_state x;
  keepout_reference ref;
  R t;
  state(in, x, ref, t);
  const int rate = keepout_law_internal_state_rate(&l.storage, &x, z, &ref, t, z_dot);
  expect(isStatus(set) && isStatus(get) && isStatus(rate), "internal state: keepout_status values");
  const int misuse = !l.live ? KEEPOUT_NOT_INITIALISED : l.kind != 1 ? KEEPOUT_WRONG_LAW : 0;
  if (misuse) {
    expect(set == misuse && get == misuse && rate == misuse, "internal state of no law, or of a law without one");
    expect(got[0] == R(7) && z_dot[0] == R(7), "a misuse writes nothing");
    return;
  }
  if (set == KEEPOUT_OK) std::memcpy(l.z, z, sizeof z);
  else expect(set == KEEPOUT_NON_FINITE && !finite3(z), "set: ok, or non_finite for a non-finite z");
  expect(get == KEEPOUT_OK && std::memcmp(got, l.z, sizeof got) == 0, "the internal state reads back as set");
  if (rate == KEEPOUT_OK) expect(finite3(z_dot), "the rate: finite");
  else expect(rate == KEEPOUT_NON_FINITE && zero3(z_dot), "the rate: non_finite with zero");
}

void smallestLambda(Instance<keepout_law>& l, FuzzedDataProvider& in) {
  keepout_state x;
  keepout_reference ref;
  R t, lambda = R(-7);
  state(in, x, ref, t);
  const int s = keepout_ftsmc_smallest_lambda(&l.storage, &x, &ref, &lambda);
  expect(isStatus(s), "smallest lambda: a keepout_status");
  if (!l.live || l.kind != 0)
    return expect(s == (l.live ? KEEPOUT_WRONG_LAW : KEEPOUT_NOT_INITIALISED) && lambda == R(-7), "lambda misuse");
  if (s == KEEPOUT_OK) expect(std::isfinite(lambda) && lambda >= R(0), "ok: a finite lambda >= 0");
  else expect(!isMisuse(s) && lambda == R(-7), "outside the domain: lambda untouched");
}

// The sky's cones for a law: any count (the law's or not), any fields, any t.
void setCones(Instance<keepout_law>& l, FuzzedDataProvider& in) {
  keepout_cone_motion m[KEEPOUT_MAX_CONES];
  const std::int32_t count = in.ConsumeIntegralInRange<std::int32_t>(-1, KEEPOUT_MAX_CONES + 1);
  for (keepout_cone_motion& z : m) {
    vector(in, z.axis_N, -1.0, 1.0);
    vector(in, z.axis_rate_N, -0.1, 0.1);
    vector(in, z.axis_rate_dot_N, -0.01, 0.01);
    z.half_angle_rad = number(in, 0.0, 3.2);
    z.half_angle_rate = number(in, -0.01, 0.01);
    z.half_angle_accel = number(in, -0.001, 0.001);
  }
  const R t = number(in, 0.0, 1000.0);
  ErrorBuffer e(in);
  const int s = keepout_law_set_cones(&l.storage, m, count, t, e.pointer(), e.size);
  e.check(s);
  if (!l.live) return expect(s == KEEPOUT_NOT_INITIALISED, "set_cones of no law");
  expect(s == KEEPOUT_OK || s == KEEPOUT_INVALID_ARGUMENT, "set_cones: ok or invalid_argument");
}

void apply(Instance<keepout_safety_filter>& f, FuzzedDataProvider& in) {
  keepout_state x;
  keepout_reference ref;
  R t, tau[3];
  state(in, x, ref, t);
  vector(in, tau, -3.0, 3.0);
  const R h_w = number(in, 0.0, 10.0);
  keepout_safety_step out, before;
  std::memset(&out, 0xa5, sizeof out);
  before = out;
  const int s = keepout_safety_filter_apply(&f.storage, &x, tau, h_w, &out);
  expect(isStatus(s), "apply: a keepout_status");
  if (!f.live) return expect(s == KEEPOUT_NOT_INITIALISED && untouched(out, before), "apply of no filter");
  const bool finite_in = finite3(x.R_NB[0]) && finite3(x.R_NB[1]) && finite3(x.R_NB[2]) && finite3(x.omega_BN_B) &&
                         finite3(tau) && std::isfinite(h_w);
  if (!finite_in) return expect(s == KEEPOUT_NON_FINITE && zero3(out.tau_B), "a non-finite input: zero torque");
  if (!(h_w >= R(0))) return expect(s == KEEPOUT_INVALID_ARGUMENT && untouched(out, before), "a negative h_w");
  expect(s == KEEPOUT_OK && finite3(out.tau_B) && !std::isnan(out.h_min), "ok: a finite torque");
  for (int i = 0; i < 3; ++i) expect(std::fabs(out.tau_B[i]) <= f.box[i], "the torque is in the box");
}

// NULL for each pointer in turn: KEEPOUT_NULL_POINTER, nothing written.
void nulls(Instance<keepout_law>& l, Instance<keepout_safety_filter>& f) {
  keepout_state x{};
  keepout_reference ref{};
  keepout_output out;
  R z[3] = {0, 0, 0}, lambda = 0;
  const keepout_ftsmc_config* none = nullptr;
  expect(keepout_law_update(&l.storage, nullptr, &ref, 0, &out) == KEEPOUT_NULL_POINTER &&
             keepout_law_update(&l.storage, &x, nullptr, 0, &out) == KEEPOUT_NULL_POINTER &&
             keepout_law_update(&l.storage, &x, &ref, 0, nullptr) == KEEPOUT_NULL_POINTER &&
             keepout_law_update(nullptr, &x, &ref, 0, &out) == KEEPOUT_NULL_POINTER &&
             keepout_law_reset(nullptr) == KEEPOUT_NULL_POINTER &&
             keepout_law_set_cones(nullptr, nullptr, 0, 0, nullptr, 0) == KEEPOUT_NULL_POINTER &&
             keepout_law_set_cones(&l.storage, nullptr, 1, 0, nullptr, 0) == KEEPOUT_NULL_POINTER &&
             keepout_law_internal_state(&l.storage, nullptr) == KEEPOUT_NULL_POINTER &&
             keepout_law_set_internal_state(nullptr, z) == KEEPOUT_NULL_POINTER &&
             keepout_law_internal_state_rate(&l.storage, &x, z, &ref, 0, nullptr) == KEEPOUT_NULL_POINTER &&
             keepout_ftsmc_smallest_lambda(&l.storage, &x, nullptr, &lambda) == KEEPOUT_NULL_POINTER &&
             keepout_law_init_ftsmc(&l.storage, none, nullptr, nullptr, 0) == KEEPOUT_NULL_POINTER &&
             keepout_safety_filter_apply(&f.storage, &x, nullptr, 0, nullptr) == KEEPOUT_NULL_POINTER &&
             keepout_kulumani_lee_config_default(nullptr) == KEEPOUT_NULL_POINTER,
         "a NULL pointer: null_pointer");
  keepout_ftsmc_config_default(nullptr);  // ignored
}

// Garbage over an instance's storage (but never the magic word of a live
// one's kind): it is then storage no init filled.
template <typename Storage>
void scribble(Instance<Storage>& i, FuzzedDataProvider& in) {
  i.open();
  const std::uint8_t b = in.ConsumeIntegral<std::uint8_t>();
  std::memset(i.storage.opaque_.bytes, b, sizeof i.storage.opaque_.bytes);
  i.live = false;
  i.kind = -1;
  i.guard();
}

}  // namespace

// Every instance back to zeroed storage, holding no object: each input runs
// from the same start, so that a finding reproduces from its input alone.
template <typename Storage>
void clear(Instance<Storage>& i) {
  i.open();
  std::memset(i.storage.opaque_.bytes, 0, sizeof i.storage.opaque_.bytes);
  i.live = false;
  i.kind = -1;
  i.guard();
}

int KEEPOUT_FUZZ_RUN(FuzzedDataProvider& in) {
  static Pool pool;  // static: its storage stays poisoned between inputs, not a stack frame's
  for (auto& l : pool.laws) clear(l);
  for (auto& f : pool.filters) clear(f);
  for (int step = 0; step < 64 && in.remaining_bytes() > 0; ++step) {
    Instance<keepout_law>& l = pool.laws[in.ConsumeIntegralInRange<int>(0, 1)];
    Instance<keepout_safety_filter>& f = pool.filters[0];
    switch (in.ConsumeIntegralInRange<int>(0, 12)) {
      case 0: initFtsmc(l, in); break;
      case 1: initKulumaniLee(l, in); break;
      case 2: initGeometricPd(l, in); break;
      case 3: initFilter(f, in); break;
      case 4: {
        const int s = keepout_law_reset(&l.storage);
        expect(s == (l.live ? KEEPOUT_OK : KEEPOUT_NOT_INITIALISED), "reset");
        for (R& v : l.z) v = R(0);
        break;
      }
      case 5: case 6: update(l, in); break;
      case 7: internalState(l, in); break;
      case 8: smallestLambda(l, in); break;
      case 9: apply(f, in); break;
      case 10: nulls(l, f); break;
      case 11:
        if (in.ConsumeBool()) scribble(l, in); else scribble(f, in);
        break;
      case 12: setCones(l, in); break;
    }
  }
  const char* name = keepout_status_string(in.ConsumeIntegral<std::int32_t>());
  expect(name != nullptr && std::strlen(name) > 0, "every int has a status name");
  return 0;
}
