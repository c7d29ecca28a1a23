#pragma once
// keepout._core: the array helpers every binding file shares.
//
// Array conventions: row-major (C order) float64; a rotation matrix is
// [..., 3, 3] with R[i, j] the row-i, column-j entry; quaternions are
// [w, x, y, z]. The pure-Python layer (python/keepout/*.py) reshapes and
// broadcasts, the C++ side sees flat batches of N items.

#include <numbers>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <cmath>
#include <cstdint>
#include <initializer_list>
#include <limits>
#include <string>
#include <vector>

#include "keepout/geometry/so3.hpp"
#include "keepout/io/columns.hpp"
#include "keepout/potential/potential.hpp"

namespace keepout::bind {

namespace py = pybind11;

inline constexpr double kRadToDeg = 180.0 / std::numbers::pi;  // the simulator's and summaryJson's factor
inline constexpr double kDegToRad = std::numbers::pi / 180.0;  // the loader's factor
inline constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

using InArray = py::array_t<double, py::array::c_style | py::array::forcecast>;
using OutArray = py::array_t<double>;

inline Mat3 matAt(const double* p) {
  Mat3 m;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) m(i, j) = p[3 * i + j];
  return m;
}
inline Vec3 vecAt(const double* p) { return Vec3(p[0], p[1], p[2]); }
inline void putMat(double* p, const Mat3& m) {
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) p[3 * i + j] = m(i, j);
}
inline void putVec(double* p, const Vec3& v) {
  for (int k = 0; k < 3; ++k) p[k] = v[k];
}
inline void putNaN(double* p, int n) {
  for (int k = 0; k < n; ++k) p[k] = kNaN;
}

inline OutArray matrix(const Mat3& m) {
  OutArray a({3, 3});
  putMat(a.mutable_data(), m);
  return a;
}
inline OutArray vector3(const Vec3& v) {
  OutArray a(3);
  putVec(a.mutable_data(), v);
  return a;
}

/// The number of items of a batch array of shape (N, tail...), checked.
inline py::ssize_t batchSize(const InArray& a, std::initializer_list<py::ssize_t> tail, const char* what) {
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

inline OutArray outArray(py::ssize_t n, std::initializer_list<py::ssize_t> tail) {
  std::vector<py::ssize_t> shape{n};
  shape.insert(shape.end(), tail.begin(), tail.end());
  return OutArray(shape);
}

inline py::list statusList(const std::vector<DomainStatus>& st) {
  py::list out;
  for (DomainStatus s : st) out.append(toString(s));
  return out;
}

/// The columns of a CSV table (keepout/io/columns.hpp) over rows, as
/// (names in CSV order, {name: column}): Real columns float64 with NaN for
/// the cells the CSV leaves empty, Integer int64, Flag bool, Text a list of
/// str holding the row's string (with any ',' the CSV writes as ';').
template <class Row>
py::tuple columnArrays(const std::vector<Column<Row>>& cols, const std::vector<Row>& rows) {
  const auto n = static_cast<py::ssize_t>(rows.size());
  py::list names;
  py::dict arrays;
  for (const Column<Row>& c : cols) {
    names.append(c.name);
    switch (c.kind) {
      case CellKind::Real: {
        OutArray a(n);
        double* p = a.mutable_data();
        for (py::ssize_t k = 0; k < n; ++k) p[k] = c.real(rows[static_cast<std::size_t>(k)]).value_or(kNaN);
        arrays[py::str(c.name)] = a;
        break;
      }
      case CellKind::Integer: {
        py::array_t<std::int64_t> a(n);
        for (py::ssize_t k = 0; k < n; ++k) a.mutable_data()[k] = c.integer(rows[static_cast<std::size_t>(k)]);
        arrays[py::str(c.name)] = a;
        break;
      }
      case CellKind::Flag: {
        py::array_t<bool> a(n);
        for (py::ssize_t k = 0; k < n; ++k) a.mutable_data()[k] = c.integer(rows[static_cast<std::size_t>(k)]) != 0;
        arrays[py::str(c.name)] = a;
        break;
      }
      case CellKind::Text: {
        py::list a;
        for (const Row& r : rows) a.append(c.text(r));
        arrays[py::str(c.name)] = a;
        break;
      }
    }
  }
  return py::make_tuple(names, arrays);
}

/// [{name, unit, description, empty_when, kind}] of a column table.
template <class Row>
py::list columnInfo(const std::vector<Column<Row>>& cols) {
  static constexpr const char* kKinds[] = {"real", "integer", "flag", "text"};
  py::list out;
  for (const Column<Row>& c : cols) {
    py::dict d;
    d["name"] = c.name;
    d["unit"] = c.unit;
    d["description"] = c.description;
    d["empty_when"] = c.empty_when;
    d["kind"] = kKinds[static_cast<int>(c.kind)];
    out.append(d);
  }
  return out;
}

}  // namespace keepout::bind
