// The C++ side of the C-interface test (tests/capi/test_capi.c): for each
// case, the law's config and cones and, for the first kSteps control steps
// of the run, the C++ law's inputs and torque, as text the C99 program reads.
//
// The states are those of the simulated run (trajectory rows, one per
// control step); the torque recorded with each is the C++ law's update()
// at that very state, so the C program, given the same numbers, must
// reproduce it. Numbers are printed with 17 significant digits, which
// round-trip a double exactly.
//
// Usage: keepout_capi_reference SOURCE_DIR OUT_DIR  (writes OUT_DIR/index.txt
// and OUT_DIR/<case>.txt)

#include <cstdio>
#include <filesystem>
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
  std::optional<SafetyFilter> filter;
  w.key("safety");
  w.integer(sc.safety.enabled ? 1 : 0);
  if (sc.safety.enabled) {
    const BrakingEnvelope env = brakingEnvelope(sc);
    filter = checked(SafetyFilter::make(sc.safety, sc.cones, sc.inertia_B, env, sc.sim.control_period), c.name);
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

  const auto law = makeController(sc.controller, sc.cones);
  // ftsmc: the smallest lambda at the first row's state (keepout_ftsmc_smallest_lambda).
  if (auto* f = dynamic_cast<FtsmcController*>(law.get())) {
    const TrajectorySample& row = run.samples.front();
    w.field("lambda_smallest", f->smallestLambda(AttitudeState{so3::fromQuaternion(row.q_NB), row.omega_B},
                                                 sc.referenceAt(row.t)));
  }
  w.key("steps");
  w.integer(kSteps);
  for (int k = 0; k < kSteps; ++k) {
    const TrajectorySample& row = run.samples[static_cast<std::size_t>(k)];
    const AttitudeState x{so3::fromQuaternion(row.q_NB), row.omega_B};
    const AttitudeReference ref = sc.referenceAt(row.t);
    if (law->hasInternalState()) law->setInternalState(row.delta_hat);
    const ControlOutput out = law->update(x, ref, row.t);
    w.key("step");
    w.num(row.t);
    w.mat(x.R_NB);
    w.vec(x.omega_BN_B);
    w.mat(ref.R_ND);
    w.vec(ref.omega_DN_D);
    w.vec(ref.omega_dot_DN_D);
    w.vec(row.delta_hat);
    w.vec(law->internalStateRate(x, row.delta_hat, ref, row.t));
    w.vec(out.tau_B);
    w.integer(static_cast<long>(out.diag.status));
    if (filter) {
      const SafetyStep f = filter->apply(x, out.tau_B);
      w.vec(f.tau_B);
      w.num(f.h_min);
      w.integer(f.cone);
      w.integer(f.active);
      w.integer(f.infeasible);
      w.integer(f.clipped);
    }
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
