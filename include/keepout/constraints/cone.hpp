#pragma once
// Keep-out cones: an inertial axis y'_i and a half-angle theta_i that the body
// boresight g must stay outside of (paper, Sec. II-C, set O_i).

#include <array>
#include <cmath>
#include <stdexcept>

#include "keepout/geometry/so3.hpp"

namespace keepout {

/// Most cones a ConeSet holds. Fixed so that the control path never
/// allocates; scenario validation rejects files with more.
inline constexpr int kMaxCones = 16;

struct Cone {
  Vec3 axis;                 // unit axis y'_i, inertial frame (or desired frame after inFrame) [-]
  double half_angle = 0.0;   // theta_i [rad]
  double cos_half = 1.0;     // cos(theta_i) [-]
  double log_norm = 0.0;     // ln(1 + cos theta_i), the barrier's normaliser [-]

  /// Domain: axis finite and non-zero (normalised here), half_angle in (0, pi).
  /// Throws std::invalid_argument outside it.
  static Cone fromAxisAngle(const Vec3& axis, double half_angle_rad) {
    const double n = axis.norm();
    if (!std::isfinite(n) || n == 0.0)
      throw std::invalid_argument("cone axis must be finite and non-zero");
    if (!(half_angle_rad > 0.0 && half_angle_rad < M_PI))
      throw std::invalid_argument("cone half-angle must be in (0, pi) rad");
    Cone c;
    c.axis = axis / n;
    c.half_angle = half_angle_rad;
    c.cos_half = std::cos(half_angle_rad);
    c.log_norm = std::log1p(c.cos_half);
    return c;
  }
};

/// A pair of cones whose closures intersect (Assumption 3 fails, ERRATA E9).
struct ConeOverlap {
  int i = -1, j = -1;           // cone indices (0-based)
  double separation = 0.0;      // angle between the axes [rad]
  double half_angle_sum = 0.0;  // theta_i + theta_j [rad]
};

/// Up to kMaxCones cones plus the body boresight they constrain.
class ConeSet {
 public:
  ConeSet() = default;
  /// Domain: boresight_B finite, non-zero (normalised here).
  explicit ConeSet(const Vec3& boresight_B) {
    const double n = boresight_B.norm();
    if (!std::isfinite(n) || n == 0.0)
      throw std::invalid_argument("boresight must be finite and non-zero");
    g_B_ = boresight_B / n;
  }

  /// Throws std::invalid_argument when the set already holds kMaxCones.
  void add(const Cone& c) {
    if (n_ >= kMaxCones) throw std::invalid_argument("at most 16 keep-out cones are supported");
    cones_[static_cast<std::size_t>(n_++)] = c;
  }

  int size() const { return n_; }
  bool empty() const { return n_ == 0; }
  const Cone& operator[](int i) const { return cones_[static_cast<std::size_t>(i)]; }
  const Vec3& boresight() const { return g_B_; }  // g, body frame, unit [-]

  /// The same cones with their axes expressed in frame D: y_i = R_ND^T y'_i.
  /// Domain: R_ND in SO(3).
  ConeSet inFrame(const Mat3& R_ND) const {
    ConeSet out = *this;
    for (int i = 0; i < n_; ++i) out.cones_[static_cast<std::size_t>(i)].axis = R_ND.transpose() * cones_[static_cast<std::size_t>(i)].axis;
    return out;
  }

  /// Admissibility margin m_i = cos(theta_i) - y_i^T R g [-], > 0 outside
  /// cone i. R maps body to the frame the axes are in. Domain: R in SO(3).
  double margin(int i, const Mat3& R) const {
    return (*this)[i].cos_half - (*this)[i].axis.dot(R * g_B_);
  }

  /// Angular margin: angle from the boresight to axis i minus theta_i [rad],
  /// > 0 outside cone i. Computed with atan2, accurate at all angles.
  double angularMargin(int i, const Mat3& R) const {
    const Vec3 b = R * g_B_;
    const Vec3& y = (*this)[i].axis;
    return std::atan2(y.cross(b).norm(), y.dot(b)) - (*this)[i].half_angle;
  }

  /// The smallest angular margin over all cones [rad]; +inf without cones.
  double minAngularMargin(const Mat3& R, int* which = nullptr) const {
    double best = INFINITY;
    for (int i = 0; i < n_; ++i) {
      const double a = angularMargin(i, R);
      if (a < best) {
        best = a;
        if (which) *which = i;
      }
    }
    return best;
  }

  /// Pairs whose closures intersect: separation <= theta_i + theta_j.
  /// Writes up to out.size() pairs, returns how many pairs overlap.
  template <std::size_t N>
  int overlaps(std::array<ConeOverlap, N>& out) const {
    int k = 0;
    for (int i = 0; i < n_; ++i)
      for (int j = i + 1; j < n_; ++j) {
        const Vec3& a = (*this)[i].axis;
        const Vec3& b = (*this)[j].axis;
        const double sep = std::atan2(a.cross(b).norm(), a.dot(b));
        const double sum = (*this)[i].half_angle + (*this)[j].half_angle;
        if (sep <= sum) {
          if (static_cast<std::size_t>(k) < N) out[static_cast<std::size_t>(k)] = {i, j, sep, sum};
          ++k;
        }
      }
    return k;
  }

 private:
  std::array<Cone, kMaxCones> cones_{};
  int n_ = 0;
  Vec3 g_B_ = Vec3::UnitX();
};

}  // namespace keepout
