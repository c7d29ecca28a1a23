#pragma once
// Keep-out cones: an inertial axis y'_i and a half-angle theta_i that the body
// boresight g must stay outside of (paper, Sec. II-C, set O_i).

#include <array>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "keepout/geometry/so3.hpp"

namespace keepout {

/// Most cones a ConeSet holds. Fixed so that the control path never
/// allocates; scenario validation rejects files with more.
inline constexpr int kMaxCones = 16;

template <typename T>
struct ConeT {
  Vec3T<T> axis = Vec3T<T>::Zero();  // unit axis y'_i, inertial frame (or desired frame after inFrame) [-]
  T half_angle = T(0);   // theta_i [rad]
  T cos_half = T(1);     // cos(theta_i) [-]
  T log_norm = T(0);     // ln(1 + cos theta_i), the barrier's normaliser [-]

  /// Domain: axis finite and non-zero (normalised here), half_angle in (0, pi).
  /// Throws std::invalid_argument outside it. (double only: a float cone is
  /// the cast of a double one, whose cosine and logarithm are then exact.)
  static ConeT fromAxisAngle(const Vec3& axis, double half_angle_rad) {
    const double n = axis.norm();
    if (!std::isfinite(n) || n == 0.0)
      throw std::invalid_argument("cone axis must be finite and non-zero");
    if (!(half_angle_rad > 0.0 && half_angle_rad < M_PI))
      throw std::invalid_argument("cone half-angle must be in (0, pi) rad");
    ConeT c;
    c.axis = axis / n;
    c.half_angle = half_angle_rad;
    c.cos_half = std::cos(half_angle_rad);
    c.log_norm = std::log1p(c.cos_half);
    return c;
  }

  /// The cone in scalar U, each field rounded from this one.
  template <typename U>
  ConeT<U> cast() const {
    ConeT<U> c;
    c.axis = axis.template cast<U>();
    c.half_angle = static_cast<U>(half_angle);
    c.cos_half = static_cast<U>(cos_half);
    c.log_norm = static_cast<U>(log_norm);
    return c;
  }
};
using Cone = ConeT<double>;

/// A pair of cones whose closures intersect (Assumption 3 fails, ERRATA E9).
struct ConeOverlap {
  int i = -1, j = -1;           // cone indices (0-based)
  double separation = 0.0;      // angle between the axes [rad]
  double half_angle_sum = 0.0;  // theta_i + theta_j [rad]
};

/// Up to kMaxCones cones plus the body boresight they constrain.
template <typename T>
class ConeSetT {
 public:
  using Vec = Vec3T<T>;
  using Mat = Mat3T<T>;

  ConeSetT() = default;
  /// Domain: boresight_B finite, non-zero (normalised here).
  explicit ConeSetT(const Vec& boresight_B) {
    const T n = boresight_B.norm();
    if (!std::isfinite(n) || n == T(0))
      throw std::invalid_argument("boresight must be finite and non-zero");
    g_B_ = boresight_B / n;
  }

  /// The set in scalar U, each cone and the boresight rounded from this one
  /// and not normalised again (cast<double>() of a double set is the set,
  /// bit for bit).
  template <typename U>
  ConeSetT<U> cast() const {
    ConeSetT<U> out;
    out.g_B_ = g_B_.template cast<U>();
    for (int i = 0; i < n_; ++i) out.add((*this)[i].template cast<U>());
    return out;
  }

  /// Throws std::invalid_argument when the set already holds kMaxCones.
  void add(const ConeT<T>& c) {
    if (n_ >= kMaxCones) throw std::invalid_argument("at most 16 keep-out cones are supported");
    cones_[static_cast<std::size_t>(n_++)] = c;
  }

  int size() const { return n_; }
  bool empty() const { return n_ == 0; }
  const ConeT<T>& operator[](int i) const { return cones_[static_cast<std::size_t>(i)]; }
  const Vec& boresight() const { return g_B_; }  // g, body frame, unit [-]

  /// The same cones with their axes expressed in frame D: y_i = R_ND^T y'_i.
  /// Domain: R_ND in SO(3).
  ConeSetT inFrame(const Mat& R_ND) const {
    ConeSetT out = *this;
    for (int i = 0; i < n_; ++i) out.cones_[static_cast<std::size_t>(i)].axis = R_ND.transpose() * cones_[static_cast<std::size_t>(i)].axis;
    return out;
  }

  /// Admissibility margin m_i = cos(theta_i) - y_i^T R g [-], > 0 outside
  /// cone i. R maps body to the frame the axes are in. Domain: R in SO(3).
  T margin(int i, const Mat& R) const {
    return (*this)[i].cos_half - (*this)[i].axis.dot(R * g_B_);
  }

  /// Angular margin: angle from the boresight to axis i minus theta_i [rad],
  /// > 0 outside cone i. Computed with atan2, accurate at all angles.
  T angularMargin(int i, const Mat& R) const { return angularMarginOf(i, R * g_B_); }
  /// The same for the boresight already in the axes' frame, b = R g [rad].
  T angularMarginOf(int i, const Vec& b) const {
    const Vec& y = (*this)[i].axis;
    return std::atan2(y.cross(b).norm(), y.dot(b)) - (*this)[i].half_angle;
  }

  /// The smallest angular margin over all cones [rad]; +inf without cones.
  T minAngularMargin(const Mat& R, int* which = nullptr) const {
    T best = std::numeric_limits<T>::infinity();
    for (int i = 0; i < n_; ++i) {
      const T a = angularMargin(i, R);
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
        const Vec& a = (*this)[i].axis;
        const Vec& b = (*this)[j].axis;
        const T sep = std::atan2(a.cross(b).norm(), a.dot(b));
        const T sum = (*this)[i].half_angle + (*this)[j].half_angle;
        if (sep <= sum) {
          if (static_cast<std::size_t>(k) < N) out[static_cast<std::size_t>(k)] = {i, j, sep, sum};
          ++k;
        }
      }
    return k;
  }

 private:
  template <typename>
  friend class ConeSetT;  // cast() sets another scalar's boresight as it is

  std::array<ConeT<T>, kMaxCones> cones_{};
  int n_ = 0;
  Vec g_B_ = Vec::UnitX();
};
using ConeSet = ConeSetT<double>;

}  // namespace keepout
