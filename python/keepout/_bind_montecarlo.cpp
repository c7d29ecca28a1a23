// keepout._core, Monte Carlo campaigns: slices of keepout::runMonteCarlo,
// their runs.csv columns, the CLI's files (keepout::writeMonteCarlo), and the
// exact dict of numpy columns that carries McRows between Dask workers.

#include <pybind11/stl.h>

#include "keepout/limits.hpp"

#include <algorithm>
#include <array>
#include <bit>
#include <cstdint>
#include <limits>
#include <optional>
#include <type_traits>
#include <stdexcept>
#include <string>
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

// ---- the transport form: a dict of numpy columns ---------------------------
// McRows cross between processes (pickle, Dask) as
//   {"format": kMcFormat, "seed": int, "columns": {field: numpy array}}
// with one column per McRow field, generated from keepout::forEachMcRowField:
// a member added to McRow is carried, or the build stops (montecarlo.hpp).
// With n rows, a field of type
//   long, int         -> int64 (n)           bool -> bool (n)
//   double            -> float64 (n), by its bits (NaN payloads and -0.0 survive)
//   optional<double>  -> float64 (n), NaN where unset, and "<field>_set" bool (n)
//   Vec3, Quat, Mat3  -> float64 (n, 3), (n, 4) as w x y z, (n, 3, 3) row-major
//   array<double, K>  -> float64 (n, K)
//   McOutcome         -> object array of its runs.csv spelling
//   std::string       -> object array of str (UTF-8; bytes that are not UTF-8
//                        as surrogate escapes, so that any string round-trips).
// Bump the format's digit when a field changes meaning: dicts of an older
// build then fail loudly.
constexpr const char* kMcFormat = "keepout.McRows/5";

template <class T>
inline constexpr bool kIsBlockArray = false;
template <std::size_t K>
inline constexpr bool kIsBlockArray<std::array<double, K>> = true;
template <class T>
inline constexpr bool kIsText = std::is_same_v<T, std::string> || std::is_same_v<T, McOutcome>;
template <class T>
inline constexpr bool kIsBlock = std::is_same_v<T, Vec3> || std::is_same_v<T, Quat> || std::is_same_v<T, Mat3> ||
                                 kIsBlockArray<T>;

[[noreturn]] void badDict(const std::string& why) {
  throw py::value_error("McRows: not a keepout McRows dict (" + why + ")");
}

// The shape of one row's value of a block field, after the row dimension.
template <class T>
std::vector<py::ssize_t> blockShape() {
  if constexpr (std::is_same_v<T, Vec3>) return {3};
  else if constexpr (std::is_same_v<T, Quat>) return {4};
  else if constexpr (std::is_same_v<T, Mat3>) return {3, 3};
  else return {static_cast<py::ssize_t>(std::tuple_size_v<T>)};
}

void putBlock(double* p, const Vec3& v) { putVec(p, v); }
void putBlock(double* p, const Mat3& m) { putMat(p, m); }
void putBlock(double* p, const Quat& q) {
  p[0] = q.w(), p[1] = q.x(), p[2] = q.y(), p[3] = q.z();
}
template <std::size_t K>
void putBlock(double* p, const std::array<double, K>& a) {
  std::copy(a.begin(), a.end(), p);
}
void getBlock(const double* p, Vec3& v) { v = vecAt(p); }
void getBlock(const double* p, Mat3& m) { m = matAt(p); }
void getBlock(const double* p, Quat& q) { q = Quat(p[0], p[1], p[2], p[3]); }  // Eigen's (w, x, y, z): as stored
template <std::size_t K>
void getBlock(const double* p, std::array<double, K>& a) {
  std::copy(p, p + K, a.begin());
}

py::object textObject(const std::string& s) {
  PyObject* o = PyUnicode_DecodeUTF8(s.data(), static_cast<py::ssize_t>(s.size()), "surrogateescape");
  if (o == nullptr) throw py::error_already_set();
  return py::reinterpret_steal<py::object>(o);
}
py::object textObject(McOutcome o) { return py::str(toString(o)); }

void readText(const py::handle& h, const std::string& name, std::string& out) {
  PyObject* b = PyUnicode_Check(h.ptr()) ? PyUnicode_AsEncodedString(h.ptr(), "utf-8", "surrogateescape") : nullptr;
  if (b == nullptr) {
    PyErr_Clear();
    badDict("column '" + name + "' holds a value that is not a str");
  }
  out = std::string(py::reinterpret_steal<py::bytes>(b));
}
void readText(const py::handle& h, const std::string& name, McOutcome& out) {
  std::string s;
  readText(h, name, s);
  if (!mcOutcomeFromString(s, out)) badDict("column '" + name + "' holds the status '" + s + "'");
}

template <class E>
py::array_t<E> newColumn(py::ssize_t n, std::vector<py::ssize_t> tail = {}) {
  tail.insert(tail.begin(), n);
  return py::array_t<E>(tail);
}

// Column `name` of dict cols: an array of element type E (object for text)
// and shape (n, tail...), C-contiguous; refused with the column's name.
py::array column(const py::dict& cols, const std::string& name, const py::dtype& dt, py::ssize_t n,
                 std::vector<py::ssize_t> tail = {}) {
  if (!cols.contains(name)) badDict("column '" + name + "' is missing");
  const py::object o = cols[name.c_str()];
  if (!py::isinstance<py::array>(o)) badDict("column '" + name + "' is not a numpy array");
  const py::array a = o;
  if (!a.dtype().equal(dt))
    badDict("column '" + name + "' has dtype " + std::string(py::str(static_cast<py::handle>(a.dtype()))) + ", not " +
            std::string(py::str(static_cast<py::handle>(dt))));
  tail.insert(tail.begin(), n);
  bool shape_ok = a.ndim() == static_cast<py::ssize_t>(tail.size());
  for (std::size_t k = 0; shape_ok && k < tail.size(); ++k) shape_ok = a.shape(static_cast<py::ssize_t>(k)) == tail[k];
  if (!shape_ok) badDict("column '" + name + "' has the wrong shape for " + std::to_string(n) + " rows");
  return py::module_::import("numpy").attr("ascontiguousarray")(a);
}

// Writes field `member` of every row into cols (two columns for an optional).
template <class T>
void putColumn(py::dict& cols, const char* name, const std::vector<McRow>& rows, T McRow::*member) {
  const auto n = static_cast<py::ssize_t>(rows.size());
  if constexpr (kIsText<T>) {
    py::list l(static_cast<std::size_t>(n));
    for (py::ssize_t i = 0; i < n; ++i) l[static_cast<std::size_t>(i)] = textObject(rows[static_cast<std::size_t>(i)].*member);
    cols[name] = py::module_::import("numpy").attr("array")(l, py::arg("dtype") = "object");  // 1-D: a str is no sequence to numpy
  } else if constexpr (std::is_same_v<T, std::optional<double>>) {
    py::array_t<double> v = newColumn<double>(n);
    py::array_t<bool> set = newColumn<bool>(n);
    for (py::ssize_t i = 0; i < n; ++i) {
      const std::optional<double>& x = rows[static_cast<std::size_t>(i)].*member;
      v.mutable_data()[i] = x ? *x : kNaN;
      set.mutable_data()[i] = x.has_value();
    }
    cols[name] = v;
    cols[(std::string(name) + "_set").c_str()] = set;
  } else if constexpr (kIsBlock<T>) {
    py::array_t<double> a = newColumn<double>(n, blockShape<T>());
    const auto w = static_cast<py::ssize_t>(a.size() / std::max<py::ssize_t>(n, 1));
    for (py::ssize_t i = 0; i < n; ++i) putBlock(a.mutable_data() + i * w, rows[static_cast<std::size_t>(i)].*member);
    cols[name] = a;
  } else if constexpr (std::is_same_v<T, bool> || std::is_same_v<T, double>) {
    py::array_t<T> a = newColumn<T>(n);
    for (py::ssize_t i = 0; i < n; ++i) a.mutable_data()[i] = rows[static_cast<std::size_t>(i)].*member;
    cols[name] = a;
  } else {
    static_assert(std::is_integral_v<T>, "a McRow field of a type the transport does not know: add it here");
    py::array_t<std::int64_t> a = newColumn<std::int64_t>(n);
    for (py::ssize_t i = 0; i < n; ++i) a.mutable_data()[i] = rows[static_cast<std::size_t>(i)].*member;
    cols[name] = a;
  }
}

// Reads field `member` of every row from cols, checking dtype and shape.
template <class T>
void getColumn(const py::dict& cols, const std::string& name, std::vector<McRow>& rows, T McRow::*member) {
  const auto n = static_cast<py::ssize_t>(rows.size());
  if constexpr (kIsText<T>) {
    const py::list l = column(cols, name, py::dtype("O"), n).attr("tolist")();
    for (py::ssize_t i = 0; i < n; ++i) readText(l[static_cast<std::size_t>(i)], name, rows[static_cast<std::size_t>(i)].*member);
  } else if constexpr (std::is_same_v<T, std::optional<double>>) {
    const py::array v = column(cols, name, py::dtype::of<double>(), n);
    const py::array set = column(cols, name + "_set", py::dtype::of<bool>(), n);
    const auto* pv = static_cast<const double*>(v.data());
    const auto* ps = static_cast<const bool*>(set.data());
    for (py::ssize_t i = 0; i < n; ++i)
      rows[static_cast<std::size_t>(i)].*member = ps[i] ? std::optional<double>(pv[i]) : std::nullopt;
  } else if constexpr (kIsBlock<T>) {
    const py::array a = column(cols, name, py::dtype::of<double>(), n, blockShape<T>());
    const auto* p = static_cast<const double*>(a.data());
    const auto w = static_cast<py::ssize_t>(a.size() / std::max<py::ssize_t>(n, 1));
    for (py::ssize_t i = 0; i < n; ++i) getBlock(p + i * w, rows[static_cast<std::size_t>(i)].*member);
  } else if constexpr (std::is_same_v<T, bool> || std::is_same_v<T, double>) {
    const py::array a = column(cols, name, py::dtype::of<T>(), n);
    const auto* p = static_cast<const T*>(a.data());
    for (py::ssize_t i = 0; i < n; ++i) rows[static_cast<std::size_t>(i)].*member = p[i];
  } else {
    const py::array a = column(cols, name, py::dtype::of<std::int64_t>(), n);
    const auto* p = static_cast<const std::int64_t*>(a.data());
    for (py::ssize_t i = 0; i < n; ++i) {
      if (p[i] < std::numeric_limits<T>::min() || p[i] > std::numeric_limits<T>::max())
        badDict("column '" + name + "' holds " + std::to_string(p[i]) + ", out of range");
      rows[static_cast<std::size_t>(i)].*member = static_cast<T>(p[i]);
    }
  }
}

py::dict mcRowsToDict(const CoreMcRows& m) {
  py::dict cols;
  forEachMcRowField([&](const char* name, auto member) { putColumn(cols, name, m.rows, member); });
  py::dict d;
  d["format"] = kMcFormat;
  d["seed"] = m.seed;
  d["columns"] = cols;
  return d;
}

// The column names of the transport form, in order.
std::vector<std::string> mcColumnNames() {
  std::vector<std::string> names;
  forEachMcRowField([&](const char* name, auto member) {
    names.emplace_back(name);
    if constexpr (std::is_same_v<std::remove_cvref_t<decltype(std::declval<McRow&>().*member)>, std::optional<double>>)
      names.push_back(std::string(name) + "_set");
  });
  return names;
}

CoreMcRows mcRowsFromDict(const py::dict& d) {
  if (!d.contains("format") || !py::isinstance<py::str>(d["format"]) || d["format"].cast<std::string>() != kMcFormat)
    badDict(std::string("format is not ") + kMcFormat + ": written by another keepout version?");
  if (!d.contains("seed") || !d.contains("columns") || !py::isinstance<py::dict>(d["columns"]))
    badDict("it needs seed and columns");
  CoreMcRows m;
  try {
    m.seed = d["seed"].cast<std::uint64_t>();
  } catch (const py::cast_error&) {
    badDict("seed is not an integer in [0, 2**64 - 1]");
  }
  const py::dict cols = d["columns"];
  const std::vector<std::string> names = mcColumnNames();
  for (const auto& kv : cols) {
    const std::string key = py::str(kv.first);
    if (std::find(names.begin(), names.end(), key) == names.end()) badDict("unknown column '" + key + "'");
  }
  if (!cols.contains("run") || !py::isinstance<py::array>(cols["run"]) || py::array(cols["run"]).ndim() != 1)
    badDict("column 'run' is missing or not 1-D");
  m.rows.resize(static_cast<std::size_t>(py::array(cols["run"]).shape(0)));
  forEachMcRowField([&](const char* name, auto member) { getColumn(cols, name, m.rows, member); });
  for (const McRow& r : m.rows)
    if (r.n_cones < 0 || r.n_cones > kMaxCones) badDict("run " + std::to_string(r.run) + " has a bad constraint count");
  return m;
}

// Bitwise equality of two values of a McRow field (NaN equals the same NaN, -0.0 is not 0.0).
bool sameBits(double a, double b) { return std::bit_cast<std::uint64_t>(a) == std::bit_cast<std::uint64_t>(b); }
bool sameBits(const double* a, const double* b, std::size_t n) {
  for (std::size_t k = 0; k < n; ++k)
    if (!sameBits(a[k], b[k])) return false;
  return true;
}
template <class T>
bool sameField(const T& a, const T& b) {
  if constexpr (std::is_same_v<T, double>) return sameBits(a, b);
  else if constexpr (std::is_same_v<T, std::optional<double>>) return a.has_value() == b.has_value() && (!a || sameBits(*a, *b));
  else if constexpr (std::is_same_v<T, Quat>) return sameBits(a.coeffs().data(), b.coeffs().data(), 4);
  else if constexpr (kIsBlock<T>) return sameBits(a.data(), b.data(), static_cast<std::size_t>(a.size()));
  else return a == b;
}

/// The same seed and the same rows, every field bit for bit.
bool sameRows(const CoreMcRows& a, const CoreMcRows& b) {
  if (a.seed != b.seed || a.rows.size() != b.rows.size()) return false;
  for (std::size_t i = 0; i < a.rows.size(); ++i) {
    bool same = true;
    forEachMcRowField([&](const char*, auto member) { same = same && sameField(a.rows[i].*member, b.rows[i].*member); });
    if (!same) return false;
  }
  return true;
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
/// status, detail and epoch_utc lists of str (detail as stored, with any ','), the rest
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
      .def("to_dict", &mcRowsToDict)
      .def_static("from_dict", &mcRowsFromDict, py::arg("state"))
      .def("same", &sameRows, py::arg("other"))
      .def_static("merge", &mergeMcRows, py::arg("parts"), py::arg("seed") = py::none())
      .def("take", &takeMcRows, py::arg("indices"))
      .def("columns", &mcColumns)
      .def("csv", &mcCsv)
      .def("summary_json", &mcSummaryText, py::arg("scenario"), py::arg("seed") = py::none())
      .def("write", &mcWrite, py::arg("dir"), py::arg("scenario"), py::arg("seed") = py::none())
      .def(py::pickle([](const CoreMcRows& r) { return mcRowsToDict(r); },
                      [](const py::dict& d) { return mcRowsFromDict(d); }));

  m.def("montecarlo", &runMonteCarloSlice, py::arg("scenario"), py::arg("first"), py::arg("last"), py::arg("seed"),
        py::arg("threads"));
  m.def("hardware_threads", [] { return std::max(1U, std::thread::hardware_concurrency()); });
  // The CLI's limit of a campaign's runs (limits.hpp), which the Dask CLI checks as keepout montecarlo does.
  m.attr("MAX_CAMPAIGN_RUNS") = limits::kMaxCampaignRuns;
  m.def("montecarlo_columns", [] { return columnInfo(monteCarloColumns()); });
}

}  // namespace keepout::bind
