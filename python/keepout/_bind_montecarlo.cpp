// keepout._core, Monte Carlo campaigns: slices of keepout::runMonteCarlo,
// their runs.csv columns, the CLI's files (keepout::writeMonteCarlo), and the
// exact binary form that pickles McRows between Dask workers.

#include <pybind11/stl.h>

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

#include "_bind.hpp"
#include "_bind_arrays.hpp"
#include "keepout/campaign/montecarlo.hpp"
#include "keepout/io/output.hpp"

namespace keepout::bind {

namespace {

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
//   "KOMCROW3"  u64 seed  u64 n  then n rows:
//   i64 run, str status, str detail, q0 w x y z, omega0 x y z, qd w x y z,
//   inertia 3x3 row-major, amplitude x y z, phase x y z, lambda,
//   opt min_margin_deg, opt min_margin_t_s, u8 violated, u8 viable_start,
//   i64 filter_active_steps, i64 filter_infeasible_steps,
//   opt max_wheel_speed_rpm, i64 wheel_torque_saturated_steps,
//   i64 wheel_speed_saturated_steps, opt settle_time_s, opt reach_time_s,
//   final_err_angle_deg, peak_torque_Nm, effort_Nms, chattering_Nm_per_s,
//   opt est_err_rms_deg, opt est_err_max_deg, opt tracker_blind_s,
//   u32 n_cones then n_cones x (cone_min_margin_deg, cone_min_margin_t_s)
// When keepout::McRow gains a field, add it to both functions below and bump
// the magic's digit (McRows pickled by an older build then fail loudly).
// McRows.PickleKeepsEveryField (python/tests/test_dask.py) fails on a field
// left out.
constexpr char kMcMagic[] = "KOMCROW3";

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
    w.u8(r.viable_start ? 1 : 0);
    w.u64(static_cast<std::uint64_t>(static_cast<std::int64_t>(r.filter_active_steps)));
    w.u64(static_cast<std::uint64_t>(static_cast<std::int64_t>(r.filter_infeasible_steps)));
    w.opt(r.max_wheel_speed_rpm);
    w.u64(static_cast<std::uint64_t>(static_cast<std::int64_t>(r.wheel_torque_saturated_steps)));
    w.u64(static_cast<std::uint64_t>(static_cast<std::int64_t>(r.wheel_speed_saturated_steps)));
    w.opt(r.settle_time_s);
    w.opt(r.reach_time_s);
    w.f64(r.final_err_angle_deg);
    w.f64(r.peak_torque_Nm);
    w.f64(r.effort_Nms);
    w.f64(r.chattering_Nm_per_s);
    w.opt(r.est_err_rms_deg);
    w.opt(r.est_err_max_deg);
    w.opt(r.tracker_blind_s);
    w.u32(static_cast<std::uint32_t>(r.n_cones));
    for (int i = 0; i < r.n_cones; ++i) {
      w.f64(r.cone_min_margin_deg[static_cast<std::size_t>(i)]);
      w.f64(r.cone_min_margin_t_s[static_cast<std::size_t>(i)]);
    }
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
    row.viable_start = r.flag();
    row.filter_active_steps = static_cast<long>(static_cast<std::int64_t>(r.u64()));
    row.filter_infeasible_steps = static_cast<long>(static_cast<std::int64_t>(r.u64()));
    row.max_wheel_speed_rpm = r.opt();
    row.wheel_torque_saturated_steps = static_cast<long>(static_cast<std::int64_t>(r.u64()));
    row.wheel_speed_saturated_steps = static_cast<long>(static_cast<std::int64_t>(r.u64()));
    row.settle_time_s = r.opt();
    row.reach_time_s = r.opt();
    row.final_err_angle_deg = r.f64();
    row.peak_torque_Nm = r.f64();
    row.effort_Nms = r.f64();
    row.chattering_Nm_per_s = r.f64();
    row.est_err_rms_deg = r.opt();
    row.est_err_max_deg = r.opt();
    row.tracker_blind_s = r.opt();
    const std::uint32_t n_cones = r.u32();
    if (n_cones > static_cast<std::uint32_t>(kMaxCones)) ByteReader::fail("bad constraint count");
    row.n_cones = static_cast<int>(n_cones);
    for (std::size_t i = 0; i < n_cones; ++i) {
      row.cone_min_margin_deg[i] = r.f64();
      row.cone_min_margin_t_s[i] = r.f64();
    }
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

/// (names in runs.csv order, {name: array}), from the one table that runs.csv
/// is written from (keepout::monteCarloColumns): run int64, violated bool,
/// status and detail lists of str (detail as stored, with any ','), the rest
/// float64 with NaN for the cells the CSV leaves empty.
py::tuple mcColumns(const CoreMcRows& m) { return columnArrays(monteCarloColumns(), m.rows); }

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

}  // namespace

void bindMonteCarlo(py::module_& m) {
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
  m.def("montecarlo_columns", [] { return columnInfo(monteCarloColumns()); });
}

}  // namespace keepout::bind
