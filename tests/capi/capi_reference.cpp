// The C++ side of the C-interface test (tests/capi/test_capi.c): for each
// case, the law's config and cones and, for the first kSteps control steps
// of the run, the C++ law's inputs and outputs, in double and in float, as
// text the C99 program reads.
//
// The states are those of the simulated run (trajectory rows, one per
// control step); the outputs recorded with each are the C++ law's update()
// (and the filter's apply()) at that very state, so the C program, given
// the same numbers, must reproduce them. Numbers are printed with 17
// significant digits, which round-trip a double (and a float) exactly.
//
// The float outputs are those of the float law and filter built from the
// inputs as the C program in float holds them: every number of the config
// and the cones rounded to float (the file's double read into a float),
// then formed in double and rounded once, as keepout.h's init functions in
// float form them (src/control/c_api_body.hpp). So the C torque in float is
// the C++ float torque of the same inputs, and a difference is the
// platform's, not the rounding of an axis. x86 writes this file; the
// aarch64 run under qemu reads it (make flight, scripts/flight.sh).
//
// Usage: keepout_capi_reference SOURCE_DIR OUT_DIR  (writes OUT_DIR/index.txt
// and OUT_DIR/<case>.txt)

#include <cstdio>
#include <filesystem>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "keepout/io/loader.hpp"
#include "keepout/simulation/checked.hpp"
#include "keepout/simulation/simulator.hpp"

using namespace keepout;

namespace {

constexpr int kSteps = 1000;

struct Case {
  const char* name;
  const char* file;
  std::vector<Override> sets;
};

// The four demo runs of `make demo`, then every other law and the filter.
const Case kCases[] = {
    {"example1", "example1.toml", {}},
    {"example1_unconstrained", "example1_unconstrained.toml", {}},
    {"example2", "example2.toml", {}},
    {"example2_unconstrained", "example2_unconstrained.toml", {}},
    {"tracking_slew", "tracking_slew.toml", {}},
    {"kulumani_lee_multi_adaptive", "kulumani_lee_multi_adaptive.toml", {}},
    {"example1_geometric_pd", "example1.toml", {{"controller.law", "\"geometric-pd\""}}},
    {"example2_cbf", "example2.toml", {{"actuator.max_torque", "[1, 1, 1]"}, {"safety.filter", "\"cbf\""}}},
    // Several sensors, keep-in zones, turning axes (docs/constraints.md).
    {"multi_sensor", "multi_sensor.toml", {}},
    {"multi_sensor_orbit", "multi_sensor_orbit.toml", {}},
    {"multi_sensor_cbf", "multi_sensor.toml", {{"actuator.max_torque", "[1, 1, 1]"}, {"safety.filter", "\"cbf\""}}},
};

class Writer {
 public:
  explicit Writer(const std::string& path) : f_(std::fopen(path.c_str(), "w")), path_(path) {
    if (!f_) throw std::runtime_error("cannot write " + path);
  }
  ~Writer() {
    if (f_) std::fclose(f_);
  }
  Writer(const Writer&) = delete;
  Writer& operator=(const Writer&) = delete;

  void key(const char* k) { std::fprintf(f_, "\n%s", k); }
  void num(double v) { std::fprintf(f_, " %.17g", v); }
  void integer(long v) { std::fprintf(f_, " %ld", v); }
  void word(const char* w) { std::fprintf(f_, " %s", w); }
  void vec(const Vec3& v) {
    for (int i = 0; i < 3; ++i) num(v[i]);
  }
  void mat(const Mat3& m) {
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) num(m(i, j));
  }
  void field(const char* k, double v) {
    key(k);
    num(v);
  }
  void close() {
    std::fputc('\n', f_);
    const bool bad = std::ferror(f_) != 0;
    if (std::fclose(f_) != 0 || bad) throw std::runtime_error("cannot write " + path_);
    f_ = nullptr;
  }

 private:
  std::FILE* f_;
  std::string path_;
};

void writeLaw(Writer& w, const Problem& p) {
  const ControllerSpec& s = p.controller;
  w.key("law");
  w.word(toString(s.law));
  switch (s.law) {
    case LawKind::Ftsmc:
    case LawKind::FtsmcUnconstrained:
    case LawKind::FtsmcTracking: {
      const FtsmcConfig& c = s.ftsmc;
      w.key("inertia_B");
      w.mat(c.inertia_B);
      w.field("alpha", c.alpha);
      w.field("beta1", c.sliding.beta1);
      w.field("beta2", c.sliding.beta2);
      w.field("p", c.sliding.p);
      w.field("q", c.sliding.q);
      w.field("epsilon", c.sliding.epsilon);
      w.field("beta3", c.beta3);
      w.field("beta4", c.beta4);
      w.field("p1", c.p1);
      w.field("q1", c.q1);
      w.field("lambda", c.lambda);
      w.field("psi_max", c.psi_max);
      w.field("boundary_layer", c.boundary_layer);
      w.field("tau_bar_d", c.tau_bar_d);
      w.field("tracking_epsilon", c.tracking_epsilon);
      break;
    }
    case LawKind::KulumaniLee: {
      const KulumaniLeeConfig& c = s.kulumani_lee;
      w.key("inertia_B");
      w.mat(c.inertia_B);
      w.key("G");
      w.vec(c.G);
      w.field("kp", c.kp);
      w.field("kv", c.kv);
      w.field("alpha", c.alpha);
      w.field("kd", c.kd);
      w.field("c", c.c);
      w.key("adaptive");
      w.integer(c.adaptive ? 1 : 0);
      break;
    }
    case LawKind::GeometricPd: {
      const GeometricPdConfig& c = s.geometric_pd;
      w.key("inertia_B");
      w.mat(c.inertia_B);
      w.field("kR", c.kR);
      w.field("kW", c.kW);
      break;
    }
  }
}

// Each constraint as a user states it: its kind, its sensor, the zone's own
// axis and half-angle (a keep-in zone is stored mirrored), its axis rate.
void writeCones(Writer& w, const ConeSet& cones) {
  w.key("sensors");
  w.integer(cones.sensorCount());
  for (int k = 0; k < cones.sensorCount(); ++k) {
    w.key("sensor");
    w.vec(cones.boresight(k));
  }
  w.key("cones");
  w.integer(cones.size());
  for (int i = 0; i < cones.size(); ++i) {
    w.key("cone");
    w.vec(cones[i].zoneAxis());
    w.num(cones[i].zoneHalfAngle());
    w.integer(cones[i].kind == ConstraintKind::KeepIn ? 1 : 0);
    w.integer(cones[i].sensor);
    w.vec(cones[i].axis_rate);
  }
}

// A double as the C program in float holds it: rounded to float, widened.
// Through a volatile float: g++ 12's -O2 vectoriser drops the rounding of a
// double -> float -> double round trip of three or more values in a row
// (Eigen's v.cast<float>().cast<double>() returns v unrounded), and the
// reference must hold the rounded value the C program reads.
double viaFloat(double v) {
  const volatile float f = static_cast<float>(v);
  return static_cast<double>(f);
}
Vec3 viaFloat(const Vec3& v) { return Vec3(viaFloat(v[0]), viaFloat(v[1]), viaFloat(v[2])); }
Mat3 viaFloat(const Mat3& m) {
  Mat3 out;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) out(i, j) = viaFloat(m(i, j));
  return out;
}

// The cones as the C interface in float builds them from the written zones
// (writeCones): each number rounded to float, then the set formed in double.
ConeSet roundedCones(const ConeSet& cones) {
  ConeSet out = checked(ConeSet::withBoresight(viaFloat(cones.boresight(0))));
  for (int k = 1; k < cones.sensorCount(); ++k) checked(out.addSensor(viaFloat(cones.boresight(k))));
  for (int i = 0; i < cones.size(); ++i) {
    const Vec3 axis = viaFloat(cones[i].zoneAxis());
    const double half = viaFloat(cones[i].zoneHalfAngle());
    Cone c = checked(cones[i].kind == ConstraintKind::KeepIn ? Cone::keepIn(axis, half) : Cone::fromAxisAngle(axis, half));
    c.axis_rate = viaFloat(cones[i].axis_rate);
    checked(out.add(c, cones[i].sensor));
  }
  return out;
}

void writeSafety(Writer& w, const Scenario& sc) {
  const BrakingEnvelope env = brakingEnvelope(sc);
  w.key("inertia_B");
  w.mat(sc.inertia_B);
  w.key("max_torque_B");
  w.vec(env.max_torque_B);
  w.field("disturbance_bound", env.disturbance_bound);
  w.key("stored_momentum");
  w.integer(env.stored_momentum ? 1 : 0);
  w.field("buffer_rad", sc.safety.buffer_rad);
  w.field("alpha", sc.safety.alpha);
  w.field("control_period", sc.sim.control_period);
}

// The float filter of the C program in float: each written number rounded.
SafetyFilterT<float> floatFilter(const Scenario& sc) {
  SafetyConfig cfg = sc.safety;
  cfg.buffer_rad = viaFloat(cfg.buffer_rad);
  cfg.alpha = viaFloat(cfg.alpha);
  BrakingEnvelope env = brakingEnvelope(sc);
  env.max_torque_B = viaFloat(env.max_torque_B);
  env.disturbance_bound = viaFloat(env.disturbance_bound);
  return checked(SafetyFilterT<float>::make(cfg, roundedCones(sc.cones), viaFloat(sc.inertia_B), env,
                                            viaFloat(sc.sim.control_period)));
}

// One scalar's law and filter, and what they give at a step.
template <typename T>
struct Run {
  std::unique_ptr<AttitudeController> law;
  std::optional<SafetyFilterT<T>> filter;

  void write(Writer& w, const AttitudeState& x, const AttitudeReference& ref, const Vec3& z, double t) const {
    if (law->hasInternalState()) law->setInternalState(z);
    const ControlOutput out = law->update(x, ref, t);
    w.vec(law->internalStateRate(x, z, ref, t));
    w.vec(out.tau_B);
    w.integer(static_cast<long>(out.diag.status));
    if (!filter) return;
    const SafetyStep f =
        filter->apply(x.cast<T>(), out.tau_B.cast<T>(), T(0)).template cast<double>();
    w.vec(f.tau_B);
    w.num(f.h_min);
    w.integer(f.cone);
    w.integer(f.active);
    w.integer(f.infeasible);
    w.integer(f.clipped);
  }
};

// ftsmc: the smallest lambda at the first row's state, in both scalars
// (keepout_ftsmc_smallest_lambda).
void writeSmallestLambda(Writer& w, const Scenario& sc, const AttitudeState& x, const AttitudeReference& ref) {
  const LawKind law = sc.controller.law;
  if (law != LawKind::Ftsmc && law != LawKind::FtsmcUnconstrained && law != LawKind::FtsmcTracking) return;
  const FtsmcConfig f = withFtsmcVariant(sc.controller.ftsmc, law);
  w.field("lambda_smallest", checked(FtsmcController(f, sc.cones).smallestLambda(x, ref)));
  FtsmcLaw<float> single(f.cast<float>(), roundedCones(sc.cones).cast<float>());
  float lambda = -1.0f;
  if (single.smallestLambda(x.cast<float>(), ref.cast<float>(), lambda) != DomainStatus::Ok)
    throw std::runtime_error("the float law's smallest lambda is outside its domain");
  w.field("lambda_smallest_f32", lambda);
}

void writeCase(const Case& c, const std::string& source_dir, const std::string& out_dir) {
  std::vector<Override> sets = c.sets;
  sets.push_back({"simulation.output_every", "1"});
  const Scenario sc = loadScenario(source_dir + "/scenarios/" + c.file, sets);
  if (sc.wheels) throw std::runtime_error(std::string(c.name) + ": a wheel case needs h_w, which rows do not carry");
  SimulationOptions opt;
  const SimulationResult run = simulate(sc, opt);
  if (run.samples.size() < static_cast<std::size_t>(kSteps))
    throw std::runtime_error(std::string(c.name) + ": the run has fewer than 1000 control steps");

  Writer w(out_dir + "/" + c.name + ".txt");
  w.key("case");
  w.word(c.name);
  writeLaw(w, sc);
  writeCones(w, sc.cones);
  w.key("safety");
  w.integer(sc.safety.enabled ? 1 : 0);
  if (sc.safety.enabled) writeSafety(w, sc);

  Run<double> d{checked(makeController(sc.controller, sc.cones)), {}};
  ControllerSpec single = sc.controller;
  single.scalar = ScalarKind::Float;
  Run<float> f{checked(makeController(single, roundedCones(sc.cones))), {}};
  if (sc.safety.enabled) {
    d.filter = checked(SafetyFilter::make(sc.safety, sc.cones, sc.inertia_B, brakingEnvelope(sc), sc.sim.control_period));
    f.filter = floatFilter(sc);
  }
  const TrajectorySample& first = run.samples.front();
  writeSmallestLambda(w, sc, AttitudeState{so3::fromQuaternion(first.q_NB), first.omega_B}, sc.referenceAt(first.t));
  w.key("steps");
  w.integer(kSteps);
  for (int k = 0; k < kSteps; ++k) {
    const TrajectorySample& row = run.samples[static_cast<std::size_t>(k)];
    const AttitudeState x{so3::fromQuaternion(row.q_NB), row.omega_B};
    const AttitudeReference ref = sc.referenceAt(row.t);
    w.key("step");
    w.num(row.t);
    w.mat(x.R_NB);
    w.vec(x.omega_BN_B);
    w.mat(ref.R_ND);
    w.vec(ref.omega_DN_D);
    w.vec(ref.omega_dot_DN_D);
    w.vec(row.delta_hat);
    d.write(w, x, ref, row.delta_hat, row.t);
    // The float law at the state as the C program in float holds it.
    const AttitudeState xf{viaFloat(x.R_NB), viaFloat(x.omega_BN_B)};
    const AttitudeReference rf{viaFloat(ref.R_ND), viaFloat(ref.omega_DN_D), viaFloat(ref.omega_dot_DN_D)};
    f.write(w, xf, rf, viaFloat(row.delta_hat), viaFloat(row.t));
  }
  w.close();
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 3) {
    std::fprintf(stderr, "usage: keepout_capi_reference SOURCE_DIR OUT_DIR\n");
    return 2;
  }
  try {
    std::filesystem::create_directories(argv[2]);
    Writer index(std::string(argv[2]) + "/index.txt");
    index.key("cases");
    index.integer(static_cast<long>(std::size(kCases)));
    for (const Case& c : kCases) {
      writeCase(c, argv[1], argv[2]);
      index.word(c.name);
    }
    index.close();
  } catch (const std::exception& e) {
    std::fprintf(stderr, "keepout_capi_reference: %s\n", e.what());
    return 1;
  }
  return 0;
}
