// keepout._core: the pybind11 bindings behind the Python package `keepout`.
//
// Everything numerical runs in the C++ library, on the same code path as the
// CLI: loading goes through keepout::parseScenario (the body of
// loadScenario), runs through keepout::simulate, outputs through
// keepout::trajectoryHeader / summaryJson / writeRun. The batch functions
// loop in C++ with the GIL released; a single state is a batch of one, so a
// batch result equals the one-by-one results bit for bit.
//
// Array conventions: row-major (C order) float64; a rotation matrix is
// [..., 3, 3] with R[i, j] the row-i, column-j entry; quaternions are
// [w, x, y, z]. The pure-Python layer (python/keepout/*.py) reshapes and
// broadcasts, this file sees flat batches of N items.

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <optional>
#include <sstream>
#include <string>
#include <string_view>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

#include "keepout/constraints/cone.hpp"
#include "keepout/control/bounds.hpp"
#include "keepout/control/ftsmc.hpp"
#include "keepout/geometry/so3.hpp"
#include "keepout/potential/potential.hpp"
#include "keepout/io/loader.hpp"
#include "keepout/io/output.hpp"
#include "keepout/campaign/montecarlo.hpp"
#include "keepout/simulation/simulator.hpp"
#include "keepout/tolerances.hpp"

#ifndef KEEPOUT_VERSION
#define KEEPOUT_VERSION "0.0.0"
#endif

namespace py = pybind11;
using namespace keepout;

namespace {

constexpr double kRadToDeg = 180.0 / M_PI;  // the simulator's and summaryJson's factor
constexpr double kDegToRad = M_PI / 180.0;  // the loader's factor
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

using InArray = py::array_t<double, py::array::c_style | py::array::forcecast>;
using OutArray = py::array_t<double>;

// ---- array helpers -----------------------------------------------------------

Mat3 matAt(const double* p) {
  Mat3 m;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) m(i, j) = p[3 * i + j];
  return m;
}
Vec3 vecAt(const double* p) { return Vec3(p[0], p[1], p[2]); }
void putMat(double* p, const Mat3& m) {
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) p[3 * i + j] = m(i, j);
}
void putVec(double* p, const Vec3& v) {
  for (int k = 0; k < 3; ++k) p[k] = v[k];
}
void putNaN(double* p, int n) {
  for (int k = 0; k < n; ++k) p[k] = kNaN;
}

OutArray matrix(const Mat3& m) {
  OutArray a({3, 3});
  putMat(a.mutable_data(), m);
  return a;
}
OutArray vector3(const Vec3& v) {
  OutArray a(3);
  putVec(a.mutable_data(), v);
  return a;
}

/// The number of items of a batch array of shape (N, tail...), checked.
py::ssize_t batchSize(const InArray& a, std::initializer_list<py::ssize_t> tail, const char* what) {
  const auto nd = static_cast<py::ssize_t>(tail.size()) + 1;
  bool ok = a.ndim() == nd;
  py::ssize_t k = 1;
  for (py::ssize_t t : tail) ok = ok && a.shape(k++) == t;
  if (!ok) {
    std::string want = "(N";
    for (py::ssize_t t : tail) want += ", " + std::to_string(t);
    throw py::value_error(std::string(what) + " must have shape " + want + ")");
  }
  return a.shape(0);
}

OutArray outArray(py::ssize_t n, std::initializer_list<py::ssize_t> tail) {
  std::vector<py::ssize_t> shape{n};
  shape.insert(shape.end(), tail.begin(), tail.end());
  return OutArray(shape);
}

py::list statusList(const std::vector<DomainStatus>& st) {
  py::list out;
  for (DomainStatus s : st) out.append(toString(s));
  return out;
}

// ---- scenarios ------------------------------------------------------------------

/// A validated scenario plus what it was built from, so that with_overrides
/// re-runs the loader on the same text with more overrides.
struct CoreScenario {
  std::string text;                  // the TOML text (file content, or generated from a dict)
  std::string source;                // the file path as given, or the from_dict label
  std::vector<Override> overrides;   // in order
  Scenario sc;
};

std::vector<Override> toOverrides(const std::vector<std::string>& args) {
  std::vector<Override> out;
  for (const std::string& a : args) out.push_back(parseOverride(a));  // the CLI's parser, the CLI's messages
  return out;
}

CoreScenario parseText(const std::string& text, const std::string& source, const std::vector<std::string>& sets) {
  CoreScenario c;
  c.text = text;
  c.source = source;
  c.overrides = toOverrides(sets);
  {
    py::gil_scoped_release nogil;
    c.sc = parseScenario(c.text, c.source, c.overrides);
  }
  return c;
}

/// loadScenario(path, overrides), keeping the text: loadScenario is "read the
/// file, then parseScenario(text, path, overrides)", and a file that cannot
/// be read is reported by loadScenario itself (the CLI's message).
CoreScenario loadFile(const std::string& path, const std::vector<std::string>& sets) {
  const std::vector<Override> ovr = toOverrides(sets);
  std::ifstream in(path, std::ios::binary);
  if (!in || std::filesystem::is_directory(path)) {
    loadScenario(path, ovr);  // throws "<path>: cannot open file"
    throw ScenarioError(path + ": cannot open file");
  }
  std::ostringstream text;
  text << in.rdbuf();
  CoreScenario c;
  c.text = text.str();
  c.source = path;
  c.overrides = ovr;
  {
    py::gil_scoped_release nogil;
    c.sc = parseScenario(c.text, c.source, c.overrides);
  }
  return c;
}

CoreScenario withOverrides(const CoreScenario& base, const std::vector<std::string>& sets) {
  CoreScenario c;
  c.text = base.text;
  c.source = base.source;
  c.overrides = base.overrides;
  for (Override& o : toOverrides(sets)) c.overrides.push_back(std::move(o));
  {
    py::gil_scoped_release nogil;
    c.sc = parseScenario(c.text, c.source, c.overrides);
  }
  return c;
}

py::list conesList(const ConeSet& cones) {
  py::list out;
  for (int i = 0; i < cones.size(); ++i) {
    py::dict d;
    d["axis"] = vector3(cones[i].axis);
    d["half_angle_deg"] = cones[i].half_angle * kRadToDeg;  // as in summary.json
    out.append(d);
  }
  return out;
}

py::dict controllerDict(const CoreScenario& c) {
  const FtsmcConfig& f = c.sc.controller.ftsmc;
  py::dict d;
  d["law"] = toString(c.sc.controller.law);
  d["alpha"] = f.alpha;
  d["beta1"] = f.sliding.beta1;
  d["beta2"] = f.sliding.beta2;
  d["beta3"] = f.beta3;
  d["beta4"] = f.beta4;
  d["p"] = f.sliding.p;
  d["q"] = f.sliding.q;
  d["p1"] = f.p1;
  d["q1"] = f.q1;
  d["epsilon"] = f.sliding.epsilon;
  d["lambda"] = f.lambda;
  d["lambda_auto"] = c.sc.controller.lambda_auto;
  d["lambda_smallest"] = c.sc.controller.lambda_smallest;
  d["psi_max"] = f.psi_max;
  d["boundary_layer"] = f.boundary_layer;
  d["tau_bar_d"] = f.tau_bar_d;
  d["constrained"] = f.constrained;
  return d;
}

py::dict disturbanceDict(const CoreScenario& c) {
  const Disturbance& dist = c.sc.disturbance;
  py::dict d;
  d["model"] = dist.name();
  d["bound"] = c.sc.disturbance_bound;
  if (dist.kind == DisturbanceKind::Constant) d["vector"] = vector3(dist.vector);
  if (dist.kind == DisturbanceKind::Sinusoid) {
    d["amplitude"] = vector3(dist.amplitude);
    d["frequency"] = vector3(dist.frequency);
    d["phase"] = vector3(dist.phase);
  }
  return d;
}

py::dict simulationDict(const CoreScenario& c) {
  const SimulationSettings& s = c.sc.sim;
  py::dict d;
  d["duration"] = s.duration;
  d["control_period"] = s.control_period;
  d["substeps"] = s.substeps;
  d["output_every"] = s.output_every;
  d["settle_tol_deg"] = s.settle_tol_deg;
  d["steps"] = s.steps();
  return d;
}

// The same keys and values as summary.json (keepout::boundsJson), plus has_cones.
py::dict boundsDict(const CoreScenario& c) {
  const PaperBounds b = computeBounds(c.sc.controller.ftsmc, c.sc.cones, c.sc.initial.R_NB, c.sc.R_ND0);
  py::dict d = py::module_::import("json").attr("loads")(boundsJson(b).dump());
  d["has_cones"] = b.has_cones;
  return d;
}

std::vector<std::string> overrideTexts(const CoreScenario& c) {
  std::vector<std::string> out;
  for (const Override& o : c.overrides) out.push_back(o.path + "=" + o.value);
  return out;
}

// ---- runs -----------------------------------------------------------------------

struct CoreResult {
  Problem problem;  // what ran: the writers take its geometry and settings
  SimulationResult r;
  int n_cones = 0;
};

CoreResult runSimulation(const CoreScenario& c, bool keep_trajectory) {
  CoreResult out;
  out.problem = c.sc;
  out.n_cones = c.sc.cones.size();
  SimulationOptions opt;
  opt.keep_trajectory = keep_trajectory;
  py::gil_scoped_release nogil;
  out.r = simulate(c.sc, opt);
  return out;
}

using Getter = std::function<double(const TrajectorySample&)>;

/// The trajectory.csv columns as (name, value) pairs, checked against
/// keepout::trajectoryHeader so that the two can never drift apart. Cells
/// the CSV leaves empty are NaN here.
std::vector<std::pair<std::string, Getter>> numericColumns(int n_cones) {
  std::vector<std::pair<std::string, Getter>> cols;
  const auto add = [&](std::string name, Getter g) { cols.emplace_back(std::move(name), std::move(g)); };
  const auto add3 = [&](const std::string& stem, std::function<const Vec3&(const TrajectorySample&)> v, bool okOnly) {
    const char* axes[] = {"_x", "_y", "_z"};
    for (int k = 0; k < 3; ++k)
      add(stem + axes[k], [v, k, okOnly](const TrajectorySample& s) {
        return okOnly && s.status != DomainStatus::Ok ? kNaN : v(s)[k];
      });
  };
  const auto okOr = [](const TrajectorySample& s, double v) { return s.status == DomainStatus::Ok ? v : kNaN; };
  add("t", [](const TrajectorySample& s) { return s.t; });
  add("q_w", [](const TrajectorySample& s) { return s.q_NB.w(); });
  add("q_x", [](const TrajectorySample& s) { return s.q_NB.x(); });
  add("q_y", [](const TrajectorySample& s) { return s.q_NB.y(); });
  add("q_z", [](const TrajectorySample& s) { return s.q_NB.z(); });
  add3("omega", [](const TrajectorySample& s) -> const Vec3& { return s.omega_B; }, false);
  add("tr_Re", [](const TrajectorySample& s) { return s.tr_Re; });
  add("err_angle_deg", [](const TrajectorySample& s) { return s.err_angle_deg; });
  add("psi", [okOr](const TrajectorySample& s) { return okOr(s, s.psi); });
  add("psi_x", [okOr](const TrajectorySample& s) { return okOr(s, s.psi_x); });
  add3("ew", [](const TrajectorySample& s) -> const Vec3& { return s.e_w; }, false);
  add3("tau_cmd", [](const TrajectorySample& s) -> const Vec3& { return s.tau_cmd; }, false);
  add3("tau", [](const TrajectorySample& s) -> const Vec3& { return s.tau; }, false);
  add3("taud", [](const TrajectorySample& s) -> const Vec3& { return s.tau_d; }, false);
  add3("S", [](const TrajectorySample& s) -> const Vec3& { return s.S; }, true);
  add3("dhat", [](const TrajectorySample& s) -> const Vec3& { return s.delta_hat; }, false);
  add3("b", [](const TrajectorySample& s) -> const Vec3& { return s.b_N; }, false);
  add("margin_deg", [n_cones](const TrajectorySample& s) { return n_cones > 0 ? s.min_margin_deg : kNaN; });
  for (int i = 0; i < n_cones; ++i)
    add("margin_" + std::to_string(i + 1) + "_deg",
        [i](const TrajectorySample& s) { return s.margin_deg[static_cast<std::size_t>(i)]; });

  std::string header;
  for (const auto& [name, g] : cols) header += name + ",";
  header += "status";
  if (header != trajectoryHeader(n_cones))
    throw std::logic_error("keepout._core: the trajectory columns are out of sync with keepout::trajectoryHeader: '" +
                           header + "' vs '" + trajectoryHeader(n_cones) + "'");
  return cols;
}

/// (names in CSV order, {name: float64 array}, status list of str).
py::tuple resultColumns(const CoreResult& res) {
  const auto cols = numericColumns(res.n_cones);
  const auto& samples = res.r.samples;
  const auto n = static_cast<py::ssize_t>(samples.size());
  py::list names;
  py::dict arrays;
  for (const auto& [name, g] : cols) {
    OutArray a(n);
    double* p = a.mutable_data();
    for (py::ssize_t k = 0; k < n; ++k) p[k] = g(samples[static_cast<std::size_t>(k)]);
    names.append(name);
    arrays[py::str(name)] = a;
  }
  names.append("status");
  py::list status;
  for (const TrajectorySample& s : samples) status.append(toString(s.status));
  return py::make_tuple(names, arrays, status);
}

std::string summaryText(const CoreResult& res) { return summaryJson(res.problem, res.r.summary).dump(); }

void writeResult(const CoreResult& res, const std::string& dir) {
  py::gil_scoped_release nogil;
  writeRun(dir, res.problem, res.r);
}

// ---- Monte Carlo campaigns ---------------------------------------------------------

/// A slice (or a merge of slices) of a campaign: the runs.csv rows, plus the
/// seed they were drawn with, so that merging rows of different campaigns or
/// summarising them under another seed is refused.
struct CoreMcRows {
  std::uint64_t seed = 0;
  std::vector<McRow> rows;
};

CoreMcRows runMonteCarloSlice(const CoreScenario& c, long first, long last, std::uint64_t seed, int threads) {
  if (first < 0 || last < first) throw py::value_error("runs must be a range of run indices >= 0 with step 1");
  if (threads < 1) throw py::value_error("threads must be >= 1");
  CoreMcRows out;
  out.seed = seed;
  py::gil_scoped_release nogil;
  out.rows = runMonteCarlo(c.sc, c.sc.montecarlo, seed, first, last, threads);
  return out;
}

// The pickle format: exact, every field. Little-endian, doubles as their
// IEEE-754 bit patterns (so NaN payloads and -0.0 survive), strings as
// u32 length + bytes, optionals as a u8 flag then the value if set.
//   "KOMCROW1"  u64 seed  u64 n  then n rows:
//   i64 run, str status, str detail, q0 w x y z, omega0 x y z, qd w x y z,
//   inertia 3x3 row-major, amplitude x y z, phase x y z, lambda,
//   opt min_margin_deg, opt min_margin_t_s, u8 violated, opt settle_time_s,
//   opt reach_time_s, final_err_angle_deg, peak_torque_Nm, effort_Nms
// When keepout::McRow gains a field, add it to both functions below and bump
// the magic's digit (McRows pickled by an older build then fail loudly).
constexpr char kMcMagic[] = "KOMCROW1";

class ByteWriter {
 public:
  void u64(std::uint64_t v) {
    for (int i = 0; i < 8; ++i) out_.push_back(static_cast<char>((v >> (8 * i)) & 0xFFu));
  }
  void u32(std::uint32_t v) {
    for (int i = 0; i < 4; ++i) out_.push_back(static_cast<char>((v >> (8 * i)) & 0xFFu));
  }
  void u8(std::uint8_t v) { out_.push_back(static_cast<char>(v)); }
  void f64(double d) {
    std::uint64_t v;
    std::memcpy(&v, &d, sizeof v);
    u64(v);
  }
  void opt(const std::optional<double>& d) {
    u8(d ? 1 : 0);
    if (d) f64(*d);
  }
  void str(const std::string& s) {
    if (s.size() > 0xFFFFFFFFu) throw std::length_error("McRows: a string is too long to serialise");
    u32(static_cast<std::uint32_t>(s.size()));
    out_ += s;
  }
  void raw(const char* p, std::size_t n) { out_.append(p, n); }
  std::string& text() { return out_; }

 private:
  std::string out_;
};

class ByteReader {
 public:
  explicit ByteReader(std::string_view in) : in_(in) {}
  std::uint64_t u64() {
    need(8);
    std::uint64_t v = 0;
    for (int i = 0; i < 8; ++i) v |= static_cast<std::uint64_t>(static_cast<unsigned char>(in_[pos_ + i])) << (8 * i);
    pos_ += 8;
    return v;
  }
  std::uint32_t u32() {
    need(4);
    std::uint32_t v = 0;
    for (int i = 0; i < 4; ++i) v |= static_cast<std::uint32_t>(static_cast<unsigned char>(in_[pos_ + i])) << (8 * i);
    pos_ += 4;
    return v;
  }
  std::uint8_t u8() {
    need(1);
    return static_cast<std::uint8_t>(in_[pos_++]);
  }
  bool flag() {
    const std::uint8_t b = u8();
    if (b > 1) fail("a flag byte is neither 0 nor 1");
    return b == 1;
  }
  double f64() {
    const std::uint64_t v = u64();
    double d;
    std::memcpy(&d, &v, sizeof d);
    return d;
  }
  std::optional<double> opt() {
    if (!flag()) return std::nullopt;
    return f64();
  }
  std::string str() {
    const std::uint32_t n = u32();
    need(n);
    std::string s(in_.substr(pos_, n));
    pos_ += n;
    return s;
  }
  std::string_view raw(std::size_t n) {
    need(n);
    const std::string_view v = in_.substr(pos_, n);
    pos_ += n;
    return v;
  }
  bool done() const { return pos_ == in_.size(); }
  [[noreturn]] static void fail(const std::string& why) {
    throw py::value_error("McRows: not a serialised keepout McRows (" + why + ")");
  }

 private:
  void need(std::size_t n) const {
    if (in_.size() - pos_ < n) fail("truncated");
  }
  std::string_view in_;
  std::size_t pos_ = 0;
};

py::bytes mcRowsToBytes(const CoreMcRows& m) {
  ByteWriter w;
  w.raw(kMcMagic, 8);
  w.u64(m.seed);
  w.u64(m.rows.size());
  for (const McRow& r : m.rows) {
    w.u64(static_cast<std::uint64_t>(static_cast<std::int64_t>(r.run)));
    w.str(toString(r.status));
    w.str(r.detail);
    for (double d : {r.q0_NB.w(), r.q0_NB.x(), r.q0_NB.y(), r.q0_NB.z()}) w.f64(d);
    for (int k = 0; k < 3; ++k) w.f64(r.omega0_B[k]);
    for (double d : {r.qd_ND.w(), r.qd_ND.x(), r.qd_ND.y(), r.qd_ND.z()}) w.f64(d);
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) w.f64(r.inertia_B(i, j));
    for (int k = 0; k < 3; ++k) w.f64(r.dist_amplitude[k]);
    for (int k = 0; k < 3; ++k) w.f64(r.dist_phase[k]);
    w.f64(r.lambda);
    w.opt(r.min_margin_deg);
    w.opt(r.min_margin_t_s);
    w.u8(r.violated ? 1 : 0);
    w.opt(r.settle_time_s);
    w.opt(r.reach_time_s);
    w.f64(r.final_err_angle_deg);
    w.f64(r.peak_torque_Nm);
    w.f64(r.effort_Nms);
  }
  return py::bytes(w.text());
}

CoreMcRows mcRowsFromBytes(const py::bytes& data) {
  const std::string text = data;  // a copy: the view below must not outlive it
  ByteReader r(text);
  if (r.raw(8) != std::string_view(kMcMagic, 8)) ByteReader::fail("bad header");
  CoreMcRows m;
  m.seed = r.u64();
  const std::uint64_t n = r.u64();
  if (n > text.size()) ByteReader::fail("bad row count");
  m.rows.resize(static_cast<std::size_t>(n));
  for (McRow& row : m.rows) {
    row.run = static_cast<long>(static_cast<std::int64_t>(r.u64()));
    if (!mcOutcomeFromString(r.str(), row.status)) ByteReader::fail("bad run status");
    row.detail = r.str();
    double q[4];
    for (double& d : q) d = r.f64();
    row.q0_NB = Quat(q[0], q[1], q[2], q[3]);  // Eigen's (w, x, y, z) constructor: stored as given
    for (int k = 0; k < 3; ++k) row.omega0_B[k] = r.f64();
    for (double& d : q) d = r.f64();
    row.qd_ND = Quat(q[0], q[1], q[2], q[3]);
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) row.inertia_B(i, j) = r.f64();
    for (int k = 0; k < 3; ++k) row.dist_amplitude[k] = r.f64();
    for (int k = 0; k < 3; ++k) row.dist_phase[k] = r.f64();
    row.lambda = r.f64();
    row.min_margin_deg = r.opt();
    row.min_margin_t_s = r.opt();
    row.violated = r.flag();
    row.settle_time_s = r.opt();
    row.reach_time_s = r.opt();
    row.final_err_angle_deg = r.f64();
    row.peak_torque_Nm = r.f64();
    row.effort_Nms = r.f64();
  }
  if (!r.done()) ByteReader::fail("trailing bytes");
  return m;
}

/// Rows of several slices of one campaign, sorted by run index (stable);
/// refuses mixed seeds and duplicate run indices.
CoreMcRows mergeMcRows(const std::vector<const CoreMcRows*>& parts, std::optional<std::uint64_t> seed) {
  CoreMcRows out;
  if (parts.empty() && !seed)
    throw py::value_error("McRows.merge: nothing to merge (give at least one McRows or a seed)");
  out.seed = seed ? *seed : parts.front()->seed;
  std::size_t n = 0;
  for (const CoreMcRows* p : parts) {
    if (p->seed != out.seed)
      throw py::value_error("McRows.merge: the parts come from different seeds (" + std::to_string(out.seed) + " and " +
                            std::to_string(p->seed) + ")");
    n += p->rows.size();
  }
  out.rows.reserve(n);
  for (const CoreMcRows* p : parts) out.rows.insert(out.rows.end(), p->rows.begin(), p->rows.end());
  std::stable_sort(out.rows.begin(), out.rows.end(), [](const McRow& a, const McRow& b) { return a.run < b.run; });
  for (std::size_t i = 1; i < out.rows.size(); ++i)
    if (out.rows[i].run == out.rows[i - 1].run)
      throw py::value_error("McRows.merge: run " + std::to_string(out.rows[i].run) + " appears more than once");
  return out;
}

CoreMcRows takeMcRows(const CoreMcRows& m, const std::vector<py::ssize_t>& idx) {
  CoreMcRows out;
  out.seed = m.seed;
  out.rows.reserve(idx.size());
  const auto n = static_cast<py::ssize_t>(m.rows.size());
  for (py::ssize_t i : idx) {
    if (i < 0 || i >= n) throw py::index_error("McRows index out of range");
    out.rows.push_back(m.rows[static_cast<std::size_t>(i)]);
  }
  return out;
}

std::uint64_t checkedSeed(const CoreMcRows& m, std::optional<std::uint64_t> seed) {
  if (seed && *seed != m.seed)
    throw py::value_error("these rows were drawn with seed " + std::to_string(m.seed) + ", not " +
                          std::to_string(*seed));
  return m.seed;
}

using McGetter = std::function<double(const McRow&)>;

/// The runs.csv numeric columns between `run` and `violated`/`status`, as
/// (name, value) pairs; checked against monteCarloCsv's header, so the two
/// cannot drift apart. Empty cells are NaN.
std::vector<std::pair<std::string, McGetter>> mcNumericColumns() {
  std::vector<std::pair<std::string, McGetter>> cols;
  const auto add = [&](std::string name, McGetter g) { cols.emplace_back(std::move(name), std::move(g)); };
  const auto opt = [](const std::optional<double>& v) { return v ? *v : kNaN; };
  add("q0_w", [](const McRow& r) { return r.q0_NB.w(); });
  add("q0_x", [](const McRow& r) { return r.q0_NB.x(); });
  add("q0_y", [](const McRow& r) { return r.q0_NB.y(); });
  add("q0_z", [](const McRow& r) { return r.q0_NB.z(); });
  add("omega0_x", [](const McRow& r) { return r.omega0_B.x(); });
  add("omega0_y", [](const McRow& r) { return r.omega0_B.y(); });
  add("omega0_z", [](const McRow& r) { return r.omega0_B.z(); });
  add("qd_w", [](const McRow& r) { return r.qd_ND.w(); });
  add("qd_x", [](const McRow& r) { return r.qd_ND.x(); });
  add("qd_y", [](const McRow& r) { return r.qd_ND.y(); });
  add("qd_z", [](const McRow& r) { return r.qd_ND.z(); });
  add("I_xx", [](const McRow& r) { return r.inertia_B(0, 0); });
  add("I_yy", [](const McRow& r) { return r.inertia_B(1, 1); });
  add("I_zz", [](const McRow& r) { return r.inertia_B(2, 2); });
  add("I_xy", [](const McRow& r) { return r.inertia_B(0, 1); });
  add("I_xz", [](const McRow& r) { return r.inertia_B(0, 2); });
  add("I_yz", [](const McRow& r) { return r.inertia_B(1, 2); });
  add("taud_amp_x", [](const McRow& r) { return r.dist_amplitude.x(); });
  add("taud_amp_y", [](const McRow& r) { return r.dist_amplitude.y(); });
  add("taud_amp_z", [](const McRow& r) { return r.dist_amplitude.z(); });
  add("taud_phase_x", [](const McRow& r) { return r.dist_phase.x(); });
  add("taud_phase_y", [](const McRow& r) { return r.dist_phase.y(); });
  add("taud_phase_z", [](const McRow& r) { return r.dist_phase.z(); });
  add("lambda", [](const McRow& r) { return r.lambda; });
  add("min_margin_deg", [opt](const McRow& r) { return opt(r.min_margin_deg); });
  add("min_margin_t_s", [opt](const McRow& r) { return opt(r.min_margin_t_s); });
  return cols;
}

std::vector<std::pair<std::string, McGetter>> mcResultColumns() {
  std::vector<std::pair<std::string, McGetter>> cols;
  const auto add = [&](std::string name, McGetter g) { cols.emplace_back(std::move(name), std::move(g)); };
  const auto opt = [](const std::optional<double>& v) { return v ? *v : kNaN; };
  add("settle_time_s", [opt](const McRow& r) { return opt(r.settle_time_s); });
  add("reach_time_s", [opt](const McRow& r) { return opt(r.reach_time_s); });
  add("final_err_angle_deg", [](const McRow& r) { return r.final_err_angle_deg; });
  add("peak_torque_Nm", [](const McRow& r) { return r.peak_torque_Nm; });
  add("effort_Nms", [](const McRow& r) { return r.effort_Nms; });
  return cols;
}

/// (names in runs.csv order, {name: array}): run int64, violated bool,
/// status and detail lists of str (detail as stored, with any ','), the
/// rest float64.
py::tuple mcColumns(const CoreMcRows& m) {
  const auto before = mcNumericColumns(), after = mcResultColumns();
  std::vector<std::string> names{"run"};
  for (const auto& c : before) names.push_back(c.first);
  names.emplace_back("violated");
  for (const auto& c : after) names.push_back(c.first);
  names.emplace_back("status");
  names.emplace_back("detail");
  std::string header;
  for (const std::string& s : names) header += (header.empty() ? "" : ",") + s;
  const std::string csv_header = monteCarloCsv({});
  if (header + "\n" != csv_header)
    throw std::logic_error("keepout._core: the Monte Carlo columns are out of sync with keepout::monteCarloCsv: '" +
                           header + "' vs '" + csv_header.substr(0, csv_header.size() - 1) + "'");
  const auto n = static_cast<py::ssize_t>(m.rows.size());
  py::dict arrays;
  py::array_t<std::int64_t> run(n);
  py::array_t<bool> violated(n);
  for (py::ssize_t k = 0; k < n; ++k) {
    run.mutable_data()[k] = m.rows[static_cast<std::size_t>(k)].run;
    violated.mutable_data()[k] = m.rows[static_cast<std::size_t>(k)].violated;
  }
  arrays["run"] = run;
  const auto fill = [&](const std::vector<std::pair<std::string, McGetter>>& cols) {
    for (const auto& [name, g] : cols) {
      OutArray a(n);
      double* p = a.mutable_data();
      for (py::ssize_t k = 0; k < n; ++k) p[k] = g(m.rows[static_cast<std::size_t>(k)]);
      arrays[py::str(name)] = a;
    }
  };
  fill(before);
  arrays["violated"] = violated;
  fill(after);
  py::list status, detail;
  for (const McRow& r : m.rows) {
    status.append(toString(r.status));
    detail.append(r.detail);
  }
  arrays["status"] = status;
  arrays["detail"] = detail;
  return py::make_tuple(names, arrays);
}

std::string mcCsv(const CoreMcRows& m) {
  py::gil_scoped_release nogil;
  return monteCarloCsv(m.rows);
}

std::string mcSummaryText(const CoreMcRows& m, const CoreScenario& c, std::optional<std::uint64_t> seed) {
  const std::uint64_t s = checkedSeed(m, seed);
  py::gil_scoped_release nogil;
  return monteCarloSummaryJson(c.sc, s, m.rows).dump(2) + "\n";  // summary.json's bytes
}

void mcWrite(const CoreMcRows& m, const std::string& dir, const CoreScenario& c, std::optional<std::uint64_t> seed) {
  const std::uint64_t s = checkedSeed(m, seed);
  py::gil_scoped_release nogil;
  writeMonteCarlo(dir, c.sc, s, m.rows);
}

// ---- the law at given states ---------------------------------------------------------

/// The scenario's law at N states (R_NB [N,3,3], omega_BN_B [N,3]) with the
/// reference at t [N]: FtsmcController::update plus the Jacobian J of e_r.
/// Law quantities are NaN where the status is not "ok"; the torque is then
/// zero (what the controller commands).
py::dict evaluateBatch(const CoreScenario& c, const InArray& R, const InArray& omega, const InArray& t) {
  const py::ssize_t n = batchSize(R, {3, 3}, "R");
  if (batchSize(omega, {3}, "omega") != n) throw py::value_error("omega must have as many rows as R");
  if (t.ndim() != 1 || t.shape(0) != n) throw py::value_error("t must have shape (N,)");
  OutArray psi = outArray(n, {}), psi_x = outArray(n, {}), psi_y = outArray(n, {}), tr = outArray(n, {});
  OutArray rho = outArray(n, {}), rho_dot = outArray(n, {}), gamma = outArray(n, {}), h = outArray(n, {});
  OutArray e_r = outArray(n, {3}), e_r_dot = outArray(n, {3}), e_w = outArray(n, {3}), S = outArray(n, {3});
  OutArray tau = outArray(n, {3}), tau_app = outArray(n, {3}), J = outArray(n, {3, 3});
  py::array_t<std::int64_t> cone(n);
  std::vector<DomainStatus> status(static_cast<std::size_t>(n));
  const double *pR = R.data(), *pw = omega.data(), *pt = t.data();
  double *o_psi = psi.mutable_data(), *o_psix = psi_x.mutable_data(), *o_psiy = psi_y.mutable_data(),
         *o_tr = tr.mutable_data(), *o_rho = rho.mutable_data(), *o_rhod = rho_dot.mutable_data(),
         *o_gam = gamma.mutable_data(), *o_h = h.mutable_data(), *o_er = e_r.mutable_data(),
         *o_erd = e_r_dot.mutable_data(), *o_ew = e_w.mutable_data(), *o_S = S.mutable_data(),
         *o_tau = tau.mutable_data(), *o_taua = tau_app.mutable_data(), *o_J = J.mutable_data();
  std::int64_t* o_cone = cone.mutable_data();
  {
    py::gil_scoped_release nogil;
    const Scenario& sc = c.sc;
    FtsmcController ctrl(sc.controller.ftsmc, sc.cones);
    ctrl.reset();
    for (py::ssize_t k = 0; k < n; ++k) {
      const AttitudeState x{matAt(pR + 9 * k), vecAt(pw + 3 * k)};
      const AttitudeReference ref = sc.referenceAt(pt[k]);
      const ControlOutput u = ctrl.update(x, ref, pt[k]);
      const ControlDiagnostics& d = u.diag;
      status[static_cast<std::size_t>(k)] = d.status;
      o_cone[k] = d.cone;
      o_tr[k] = d.tr_Re;
      putVec(o_ew + 3 * k, d.e_w);
      putVec(o_tau + 3 * k, u.tau_B);
      Vec3 applied = u.tau_B;
      if (sc.actuator.enabled)
        for (int a = 0; a < 3; ++a) applied[a] = std::clamp(applied[a], -sc.actuator.max_torque[a], sc.actuator.max_torque[a]);
      putVec(o_taua + 3 * k, applied);
      if (d.status == DomainStatus::Ok) {
        const Mat3 R_DB = ref.R_ND.transpose() * x.R_NB;
        const PotentialEval pot =
            evaluatePotential(R_DB, sc.cones.inFrame(ref.R_ND), sc.controller.ftsmc.alpha, sc.controller.ftsmc.constrained, true);
        o_psi[k] = d.psi;
        o_psix[k] = d.psi_x;
        o_psiy[k] = d.psi_y;
        o_rho[k] = d.rho;
        o_rhod[k] = d.rho_dot;
        o_gam[k] = d.gamma;
        o_h[k] = d.h;
        putVec(o_er + 3 * k, d.e_r);
        putVec(o_erd + 3 * k, d.e_r_dot);
        putVec(o_S + 3 * k, d.S);
        putMat(o_J + 9 * k, pot.J_er_wrt_dR);
      } else {
        o_psi[k] = o_psix[k] = o_psiy[k] = o_rho[k] = o_rhod[k] = o_gam[k] = o_h[k] = kNaN;
        putNaN(o_er + 3 * k, 3);
        putNaN(o_erd + 3 * k, 3);
        putNaN(o_S + 3 * k, 3);
        putNaN(o_J + 9 * k, 9);
      }
    }
  }
  py::dict out;
  out["status"] = statusList(status);
  out["cone"] = cone;
  out["tr_Re"] = tr;
  out["psi"] = psi;
  out["psi_x"] = psi_x;
  out["psi_y"] = psi_y;
  out["e_r"] = e_r;
  out["J"] = J;
  out["e_r_dot"] = e_r_dot;
  out["e_w"] = e_w;
  out["S"] = S;
  out["rho"] = rho;
  out["rho_dot"] = rho_dot;
  out["gamma"] = gamma;
  out["h"] = h;
  out["tau"] = tau;
  out["tau_applied"] = tau_app;
  return out;
}

/// Per-cone margins at N attitudes R_NB [N,3,3]: angular [deg] and cos units.
py::dict marginsBatch(const CoreScenario& c, const InArray& R) {
  const py::ssize_t n = batchSize(R, {3, 3}, "R");
  const ConeSet& cones = c.sc.cones;
  const py::ssize_t nc = cones.size();
  OutArray deg = outArray(n, {nc}), cosm = outArray(n, {nc}), mindeg = outArray(n, {});
  const double* pR = R.data();
  double *o_deg = deg.mutable_data(), *o_cos = cosm.mutable_data(), *o_min = mindeg.mutable_data();
  {
    py::gil_scoped_release nogil;
    for (py::ssize_t k = 0; k < n; ++k) {
      const Mat3 Rk = matAt(pR + 9 * k);
      double best = INFINITY;
      for (int i = 0; i < nc; ++i) {
        const double a = cones.angularMargin(i, Rk) * kRadToDeg;  // as the simulator's margin_i_deg
        o_deg[k * nc + i] = a;
        o_cos[k * nc + i] = cones.margin(i, Rk);
        best = std::min(best, a);
      }
      o_min[k] = nc > 0 ? best : kNaN;
    }
  }
  py::dict out;
  out["deg"] = deg;
  out["cos"] = cosm;
  out["min_deg"] = mindeg;
  return out;
}

/// Admissible: every cone margin m_i > 0 (cos units, the numbers of
/// marginsBatch) and R_e = R_ND(t)^T R not antipodal (s^2 > tol::kMinS2).
py::array_t<bool> admissibleBatch(const CoreScenario& c, const InArray& R, const InArray& t) {
  const py::ssize_t n = batchSize(R, {3, 3}, "R");
  if (t.ndim() != 1 || t.shape(0) != n) throw py::value_error("t must have shape (N,)");
  py::array_t<bool> out(n);
  const double *pR = R.data(), *pt = t.data();
  bool* o = out.mutable_data();
  {
    py::gil_scoped_release nogil;
    const Scenario& sc = c.sc;
    for (py::ssize_t k = 0; k < n; ++k) {
      const Mat3 Rk = matAt(pR + 9 * k);
      bool ok = Rk.allFinite();
      for (int i = 0; ok && i < sc.cones.size(); ++i) ok = sc.cones.margin(i, Rk) > 0.0;
      if (ok) {
        const Mat3 R_DB = sc.referenceAt(pt[k]).R_ND.transpose() * Rk;
        ok = evaluatePotential(R_DB, ConeSet(), sc.controller.ftsmc.alpha, false, false).s2 > tol::kMinS2;
      }
      o[k] = ok;
    }
  }
  return out;
}

/// The potential alone at N error attitudes R_e [N,3,3] for explicit cones
/// (axes [K,3] in the desired frame, half-angles [K] in deg).
py::dict potentialBatch(const InArray& R_DB, const InArray& axes, const InArray& half_deg, double alpha,
                        const InArray& boresight, bool barrier) {
  const py::ssize_t n = batchSize(R_DB, {3, 3}, "R_e");
  const py::ssize_t nc = batchSize(axes, {3}, "cone axes");
  if (half_deg.ndim() != 1 || half_deg.shape(0) != nc)
    throw py::value_error("need one half_angle_deg per cone axis");
  if (boresight.ndim() != 1 || boresight.shape(0) != 3) throw py::value_error("boresight must have shape (3,)");
  if (nc > kMaxCones) throw py::value_error("at most " + std::to_string(kMaxCones) + " keep-out cones are supported");
  if (!(alpha > 0.0) || !std::isfinite(alpha)) throw py::value_error("alpha must be a finite number > 0");
  ConeSet cones(vecAt(boresight.data()));
  for (py::ssize_t i = 0; i < nc; ++i) {
    const double hd = half_deg.data()[i];
    if (!(hd > 0.0 && hd < 180.0)) throw py::value_error("half_angle_deg must be in (0, 180) deg");
    cones.add(Cone::fromAxisAngle(vecAt(axes.data() + 3 * i), hd * kDegToRad));
  }
  OutArray psi = outArray(n, {}), psi_x = outArray(n, {}), psi_y = outArray(n, {}), s2 = outArray(n, {});
  OutArray e_r = outArray(n, {3}), e_b = outArray(n, {3}), J = outArray(n, {3, 3});
  py::array_t<std::int64_t> worst(n);
  std::vector<DomainStatus> status(static_cast<std::size_t>(n));
  const double* pR = R_DB.data();
  double *o_psi = psi.mutable_data(), *o_psix = psi_x.mutable_data(), *o_psiy = psi_y.mutable_data(),
         *o_s2 = s2.mutable_data(), *o_er = e_r.mutable_data(), *o_eb = e_b.mutable_data(), *o_J = J.mutable_data();
  std::int64_t* o_w = worst.mutable_data();
  {
    py::gil_scoped_release nogil;
    for (py::ssize_t k = 0; k < n; ++k) {
      const PotentialEval p = evaluatePotential(matAt(pR + 9 * k), cones, alpha, barrier, true);
      status[static_cast<std::size_t>(k)] = p.status;
      o_w[k] = p.worst_cone;
      o_s2[k] = p.s2;
      if (p.status == DomainStatus::Ok) {
        o_psi[k] = p.psi;
        o_psix[k] = p.psi_x;
        o_psiy[k] = p.psi_y;
        putVec(o_er + 3 * k, p.e_r);
        putVec(o_eb + 3 * k, p.e_b);
        putMat(o_J + 9 * k, p.J_er_wrt_dR);
      } else {
        o_psi[k] = o_psix[k] = o_psiy[k] = kNaN;
        putNaN(o_er + 3 * k, 3);
        putNaN(o_eb + 3 * k, 3);
        putNaN(o_J + 9 * k, 9);
      }
    }
  }
  py::dict out;
  out["status"] = statusList(status);
  out["worst_cone"] = worst;
  out["s2"] = s2;
  out["psi"] = psi;
  out["psi_x"] = psi_x;
  out["psi_y"] = psi_y;
  out["e_r"] = e_r;
  out["e_b"] = e_b;
  out["J"] = J;
  return out;
}

// ---- SO(3) helpers, batched ------------------------------------------------------

template <class F>
OutArray mapMat(const InArray& a, std::initializer_list<py::ssize_t> in_tail, std::initializer_list<py::ssize_t> out_tail,
                const char* what, F f) {
  const py::ssize_t n = batchSize(a, in_tail, what);
  py::ssize_t in_size = 1, out_size = 1;
  for (auto s : in_tail) in_size *= s;
  for (auto s : out_tail) out_size *= s;
  OutArray out = outArray(n, out_tail);
  const double* p = a.data();
  double* o = out.mutable_data();
  {
    py::gil_scoped_release nogil;
    for (py::ssize_t k = 0; k < n; ++k) f(p + in_size * k, o + out_size * k);
  }
  return out;
}

py::dict tolerances() {
  py::dict d;
  d["kSmallAngle"] = tol::kSmallAngle;
  d["kNearPiCos"] = tol::kNearPiCos;
  d["kMinS2"] = tol::kMinS2;
  d["kMinMargin"] = tol::kMinMargin;
  d["kBoundaryMargin"] = tol::kBoundaryMargin;
  d["kAntipodeInput"] = tol::kAntipodeInput;
  d["kRotationInput"] = tol::kRotationInput;
  d["kUnitNorm"] = tol::kUnitNorm;
  d["kInertiaSymmetry"] = tol::kInertiaSymmetry;
  d["kStepCount"] = tol::kStepCount;
  d["kTinyNorm"] = tol::kTinyNorm;
  d["kReachTol"] = kReachTol;
  d["kMaxCones"] = kMaxCones;
  return d;
}

}  // namespace

PYBIND11_MODULE(_core, m) {
  m.doc() = "keepout._core: bindings of the keepout C++ library (use the `keepout` package, not this module)";
  m.attr("__version__") = KEEPOUT_VERSION;

  // ScenarioError is a ValueError whose message is exactly what() of the C++
  // keepout::ScenarioError, i.e. the CLI's line minus "keepout: error: ".
  static py::exception<ScenarioError> scenario_error(m, "ScenarioError", PyExc_ValueError);
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const ScenarioError& e) {
      scenario_error(e.what());
    }
  });

  py::class_<CoreScenario>(m, "Scenario")
      .def_property_readonly("name", [](const CoreScenario& c) { return c.sc.name; })
      .def_property_readonly("source", [](const CoreScenario& c) { return c.source; })
      .def_property_readonly("text", [](const CoreScenario& c) { return c.text; })
      .def_property_readonly("overrides", &overrideTexts)
      .def_property_readonly("law", [](const CoreScenario& c) { return std::string(toString(c.sc.controller.law)); })
      .def_property_readonly("inertia", [](const CoreScenario& c) { return matrix(c.sc.inertia_B); })
      .def_property_readonly("boresight", [](const CoreScenario& c) { return vector3(c.sc.cones.boresight()); })
      .def_property_readonly("cones", [](const CoreScenario& c) { return conesList(c.sc.cones); })
      .def_property_readonly("initial_R", [](const CoreScenario& c) { return matrix(c.sc.initial.R_NB); })
      .def_property_readonly("initial_omega", [](const CoreScenario& c) { return vector3(c.sc.initial.omega_BN_B); })
      .def_property_readonly("desired_R", [](const CoreScenario& c) { return matrix(c.sc.R_ND0); })
      .def_property_readonly("desired_omega", [](const CoreScenario& c) { return vector3(c.sc.omega_DN_D); })
      .def_property_readonly("controller", &controllerDict)
      .def_property_readonly("disturbance", &disturbanceDict)
      .def_property_readonly("simulation", &simulationDict)
      .def_property_readonly("max_torque", [](const CoreScenario& c) -> py::object {
        return c.sc.actuator.enabled ? py::object(vector3(c.sc.actuator.max_torque)) : py::object(py::none());
      })
      .def_property_readonly("strict_assumption3", [](const CoreScenario& c) { return c.sc.strict_assumption3; })
      .def_property_readonly("assumption3_holds", [](const CoreScenario& c) { return c.sc.assumption3_holds; })
      .def_property_readonly("warnings", [](const CoreScenario& c) { return c.sc.warnings; })
      .def("bounds", &boundsDict)
      .def("reference_at", [](const CoreScenario& c, double t) {
        const AttitudeReference ref = c.sc.referenceAt(t);
        return py::make_tuple(matrix(ref.R_ND), vector3(ref.omega_DN_D), vector3(ref.omega_dot_DN_D));
      });

  m.def("load_file", &loadFile, py::arg("path"), py::arg("overrides"));
  m.def("parse_text", &parseText, py::arg("text"), py::arg("source"), py::arg("overrides"));
  m.def("with_overrides", &withOverrides, py::arg("scenario"), py::arg("overrides"));
  m.def("parse_override", [](const std::string& arg) {
    const Override o = parseOverride(arg);
    return py::make_tuple(o.path, o.value);
  });

  py::class_<CoreResult>(m, "Result")
      .def_property_readonly("n_cones", [](const CoreResult& r) { return r.n_cones; })
      .def_property_readonly("n_rows", [](const CoreResult& r) { return r.r.samples.size(); })
      .def_property_readonly("status", [](const CoreResult& r) { return std::string(toString(r.r.summary.status)); })
      .def("columns", &resultColumns)
      .def("summary_json", &summaryText)
      .def("csv_text", [](const CoreResult& r) { return trajectoryCsv(r.r, r.n_cones); })
      .def("write", &writeResult, py::arg("dir"));

  m.def("simulate", &runSimulation, py::arg("scenario"), py::arg("keep_trajectory") = true);
  m.def("trajectory_header", [](int n_cones) { return trajectoryHeader(n_cones); }, py::arg("n_cones"));

  py::class_<CoreMcRows>(m, "McRows")
      .def("__len__", [](const CoreMcRows& r) { return r.rows.size(); })
      .def_property_readonly("seed", [](const CoreMcRows& r) { return r.seed; })
      .def("to_bytes", &mcRowsToBytes)
      .def_static("from_bytes", &mcRowsFromBytes, py::arg("data"))
      .def_static("merge", &mergeMcRows, py::arg("parts"), py::arg("seed") = py::none())
      .def("take", &takeMcRows, py::arg("indices"))
      .def("columns", &mcColumns)
      .def("csv", &mcCsv)
      .def("summary_json", &mcSummaryText, py::arg("scenario"), py::arg("seed") = py::none())
      .def("write", &mcWrite, py::arg("dir"), py::arg("scenario"), py::arg("seed") = py::none())
      .def(py::pickle([](const CoreMcRows& r) { return mcRowsToBytes(r); },
                      [](const py::bytes& b) { return mcRowsFromBytes(b); }));

  m.def("montecarlo", &runMonteCarloSlice, py::arg("scenario"), py::arg("first"), py::arg("last"), py::arg("seed"),
        py::arg("threads"));
  m.def("hardware_threads", [] { return std::max(1U, std::thread::hardware_concurrency()); });

  m.def("evaluate", &evaluateBatch, py::arg("scenario"), py::arg("R"), py::arg("omega"), py::arg("t"));
  m.def("margins", &marginsBatch, py::arg("scenario"), py::arg("R"));
  m.def("admissible", &admissibleBatch, py::arg("scenario"), py::arg("R"), py::arg("t"));
  m.def("potential", &potentialBatch, py::arg("R_e"), py::arg("axes"), py::arg("half_angle_deg"), py::arg("alpha"),
        py::arg("boresight"), py::arg("barrier"));

  m.def("so3_exp", [](const InArray& a) {
    return mapMat(a, {3}, {3, 3}, "rotvec", [](const double* p, double* o) { putMat(o, so3::exp(vecAt(p))); });
  });
  m.def("so3_log", [](const InArray& a) {
    return mapMat(a, {3, 3}, {3}, "R", [](const double* p, double* o) { putVec(o, so3::log(matAt(p))); });
  });
  m.def("so3_angle", [](const InArray& a) {
    return mapMat(a, {3, 3}, {}, "R", [](const double* p, double* o) { *o = so3::angle(matAt(p)); });
  });
  m.def("so3_project", [](const InArray& a) {
    return mapMat(a, {3, 3}, {3, 3}, "R", [](const double* p, double* o) { putMat(o, so3::project(matAt(p))); });
  });
  m.def("quat_to_matrix", [](const InArray& a) {
    return mapMat(a, {4}, {3, 3}, "q", [](const double* p, double* o) {
      const double n = std::sqrt(p[0] * p[0] + p[1] * p[1] + p[2] * p[2] + p[3] * p[3]);
      if (!(n > 0.0) || !std::isfinite(n)) {
        putNaN(o, 9);
        return;
      }
      putMat(o, so3::fromQuaternion(Quat(p[0], p[1], p[2], p[3])));
    });
  });
  m.def("matrix_to_quat", [](const InArray& a) {
    return mapMat(a, {3, 3}, {4}, "R", [](const double* p, double* o) {
      const Quat q = so3::toQuaternion(matAt(p));
      o[0] = q.w();
      o[1] = q.x();
      o[2] = q.y();
      o[3] = q.z();
    });
  });
  m.def("tolerances", &tolerances);
}
