#pragma once
// The settle test of the run metrics: whether the error angle
// so3::angle(R_DB) [deg] exceeds settle_tol, with the atan2 taken only when
// the cosine of the angle, c = (tr R_DB - 1)/2, is within kSlack of
// cos(settle_tol): outside that band the comparison of c decides it
// (|d acos/dc| >= 1 leaves a gap of kSlack rad, against ~1e-16 of
// rounding), with the same answer. A tolerance of pi or more is always
// decided by the atan2.

#include <cmath>
#include <numbers>

#include "keepout/geometry/so3.hpp"

namespace keepout::sim {

inline constexpr double kRadToDeg = 180.0 / std::numbers::pi;

class SettleGate {
 public:
  explicit SettleGate(double tol_deg) : tol_deg_(tol_deg) {
    const double tol_rad = tol_deg / kRadToDeg;
    gated_ = tol_rad >= 0.0 && tol_rad < std::numbers::pi - 1e-6;
    cos_tol_ = std::cos(tol_rad);
  }
  /// Whether the angle of R_DB = R_ND^T R_NB exceeds the tolerance. With
  /// exact (the last step), err_deg is always the atan2 angle [deg];
  /// otherwise only when it was needed. The gate's trace is the sum of the
  /// entrywise products, tr(R_ND^T R_NB), without forming the product.
  bool unsettled(const Mat3& R_ND, const Mat3& R_NB, bool exact, double& err_deg) const {
    if (gated_ && !exact) {
      const double c = 0.5 * (R_ND.cwiseProduct(R_NB).sum() - 1.0);
      if (c < cos_tol_ - kSlack) return true;
      if (c > cos_tol_ + kSlack) return false;
    }
    err_deg = so3::angle(Mat3(R_ND.transpose() * R_NB)) * kRadToDeg;
    return err_deg > tol_deg_;
  }

 private:
  static constexpr double kSlack = 1e-9;
  double tol_deg_;
  double cos_tol_ = 1.0;
  bool gated_ = false;
};

}  // namespace keepout::sim
