// keepout._core, SO(3): keepout::so3 over batches (exp, log, angle,
// project, quaternions), and the library's tolerances by their C++ names.

#include <cmath>
#include <initializer_list>

#include "_bind.hpp"
#include "_bind_arrays.hpp"
#include "keepout/constraints/cone.hpp"
#include "keepout/simulation/simulator.hpp"
#include "keepout/tolerances.hpp"

namespace keepout::bind {

namespace {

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

void bindSo3(py::module_& m) {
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

}  // namespace keepout::bind
