#pragma once
// The C interface's field checks (c_api_body.hpp), for either scalar: each
// config field against the range the scenario schema gives its key, and the
// one-line message that names the first bad field, its value and what is
// allowed. The message is written without printf (decimal.hpp), truncated
// and NUL-terminated as snprintf would write it.

#include <Eigen/Eigenvalues>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <numbers>

#include "keepout/constraints/cone.hpp"
#include "keepout/control/decimal.hpp"
#include "keepout/control/gain_table.hpp"
#include "keepout/geometry/so3.hpp"
#include "keepout/limits.hpp"
#include "keepout/tolerances.hpp"

namespace keepout::capi {

/// The caller's error buffer: text appended up to size - 1 characters, always
/// NUL-terminated (nothing when out is NULL or size is 0).
class MessageBuffer {
 public:
  MessageBuffer(char* out, std::size_t size) : out_(out), size_(size) {
    if (out_ && size_ > 0) out_[0] = '\0';
  }
  MessageBuffer& text(const char* s);
  MessageBuffer& number(double v, int precision = 17) { return text(formatGeneral(v, precision).text); }
  MessageBuffer& integer(long v);
  MessageBuffer& vector(const double v[3]);

 private:
  char* out_;
  std::size_t size_;
  std::size_t length_ = 0;
};

/// A field's name: head, then "[index]" when index >= 0, then tail
/// ("cones", 3, ".axis_N" is cones[3].axis_N).
struct Field {
  const char* head = "";
  int index = -1;
  const char* tail = "";
};

template <typename R>
Vec3 toVec3(const R a[3]) {
  return Vec3(static_cast<double>(a[0]), static_cast<double>(a[1]), static_cast<double>(a[2]));
}
template <typename R>
Mat3 toMat3(const R a[3][3]) {
  Mat3 m;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) m(i, j) = static_cast<double>(a[i][j]);
  return m;
}

// The first failure writes its message and later checks are skipped, so the
// message is about the first bad field in the struct's order. Values are
// checked in double (a float widens exactly), as the C++ boundary checks them.
class FieldCheck {
 public:
  FieldCheck(const char* type, char* error, std::size_t size) : type_(type), error_(error), size_(size) {}
  bool ok() const { return ok_; }

  void number(const Field& f, double v, double lo, double hi, bool lo_open, bool hi_open, const char* allowed);
  void holds(const Field& f, double v, bool good, const char* allowed);
  void positive(const Field& f, double v) { number(f, v, 0.0, std::numeric_limits<double>::infinity(), true, true, "finite and > 0"); }
  void nonNegative(const Field& f, double v) { number(f, v, 0.0, std::numeric_limits<double>::infinity(), false, true, "finite and >= 0"); }
  void gain(const Field& f, double v, GainDomain d);
  void flag(const Field& f, std::int32_t v);
  void within(const Field& f, std::int32_t v, std::int32_t lo, std::int32_t hi, const char* allowed);
  void finiteVector(const Field& f, const Vec3& v);
  void vector(const Field& f, const Vec3& v, const char* allowed, bool positive_components);
  void inertia(const Field& f, const Mat3& J);

  /// Every sensor and constraint of a C cone set (keepout_cone_set in R).
  template <typename ConeSetC>
  void cones(const ConeSetC& c);
  /// Every axis of c fixed: the safety filter's braking backup ends at rest,
  /// where a turning axis still closes (docs/constraints.md, C7).
  template <typename ConeSetC>
  void fixedAxes(const ConeSetC& c);

 private:
  MessageBuffer begin(Field f);  // "type.field", the start of every message

  const char* type_;
  char* error_;
  std::size_t size_;
  bool ok_ = true;
};

template <typename ConeSetC>
void FieldCheck::cones(const ConeSetC& c) {
  if (!ok_) return;
  FieldCheck sub("keepout_cone_set", error_, size_);
  sub.within({"sensor_count"}, c.sensor_count, 1, kMaxSensors, "in 1 .. KEEPOUT_MAX_SENSORS (8)");
  for (int k = 0; sub.ok() && k < c.sensor_count; ++k)
    sub.vector({"sensors_B", k}, toVec3(c.sensors_B[k]), "finite and non-zero", false);
  sub.within({"count"}, c.count, 0, kMaxCones, "in 0 .. KEEPOUT_MAX_CONES (16)");
  for (int i = 0; sub.ok() && i < c.count; ++i) {
    const auto& z = c.cones[i];
    sub.vector({"cones", i, ".axis_N"}, toVec3(z.axis_N), "finite and non-zero", false);
    // The scenario loader's smallest cone (limits.hpp): below it the cosine
    // no longer resolves the cone.
    sub.number({"cones", i, ".half_angle_rad"}, static_cast<double>(z.half_angle_rad),
               limits::kMinHalfAngleDeg * std::numbers::pi / 180.0, std::numbers::pi, false, true,
               "in [1e-3 deg, pi) (limits.hpp, kMinHalfAngleDeg)");
    sub.within({"cones", i, ".kind"}, z.kind, 0, 1, "KEEPOUT_KEEP_OUT (0) or KEEPOUT_KEEP_IN (1)");
    sub.within({"cones", i, ".sensor"}, z.sensor, 0, c.sensor_count - 1, "a sensor index, 0 .. sensor_count - 1");
    sub.finiteVector({"cones", i, ".axis_rate_N"}, toVec3(z.axis_rate_N));
  }
  ok_ = sub.ok();
}

template <typename ConeSetC>
void FieldCheck::fixedAxes(const ConeSetC& c) {
  for (int i = 0; ok_ && i < c.count; ++i) {
    const Vec3 w = toVec3(c.cones[i].axis_rate_N);
    if (w != Vec3::Zero()) {
      ok_ = false;
      const double v[3] = {w[0], w[1], w[2]};
      MessageBuffer(error_, size_)
          .text("keepout_cone_set.cones[")
          .integer(i)
          .text("].axis_rate_N = ")
          .vector(v)
          .text(": must be zero for the safety filter, whose braking barrier holds for fixed axes only "
                "(docs/constraints.md, C7)");
    }
  }
}

}  // namespace keepout::capi
