#pragma once
// Reference trajectories R_d(t), omega_d(t), domega_d/dt(t), all analytic
// (nothing is differentiated numerically). A trajectory is a list of
// segments, each starting where the previous one ended:
//   spin: R_d(t) = R_s exp((t - t_s) w^), w constant in the desired frame
//   slew: R_d(t) = R_s exp(theta(t) u^), theta = Theta s(tau), tau = (t - t_s)/T,
//         s(tau) = 10 tau^3 - 15 tau^4 + 6 tau^5 (zero rate and acceleration
//         at both ends), omega_d = theta_dot u, domega_d/dt = theta_ddot u
//   hold: R_d(t) = R_s, zero rate
//   table: R_d(t) = R_s exp(p(tau)^), tau = (t - t_s)/T, p a quintic with
//         p(0) = 0: the interval between two rows of an imported profile,
//         matching omega_d and domega_d/dt at both rows, so that R_d is C^2
//         and passes through every row exactly (docs/tracking.md, "Imported
//         profiles")
// After the last segment a spin keeps spinning and a slew or hold holds. A
// table ends with a spin at its last row's rate.

#include <array>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "keepout/constraints/cone.hpp"
#include "keepout/control/controller.hpp"

namespace keepout {

/// The [desired] model a reference came from (docs/tracking.md): reports
/// name it and the loader's checks branch on it.
enum class ReferenceModel { Constant, Spin, Slew, Sequence, Table };
/// The scenario's spelling: constant | spin | slew | sequence | table.
const char* toString(ReferenceModel m);
/// The model spelled s; false if there is none.
bool referenceModelFromString(std::string_view s, ReferenceModel& out);

class ReferenceTrajectory {
 public:
  enum class Kind { Spin, Slew, Hold, Table };
  struct Segment {
    Kind kind = Kind::Hold;
    double t_start = 0.0;            // [s]
    double duration = 0.0;           // [s] (ignored for the last segment's extension)
    Mat3 R_start = Mat3::Identity(); // R_d at t_start
    Vec3 omega_D = Vec3::Zero();     // spin rate, desired frame [rad/s]
    Vec3 axis = Vec3::UnitX();       // slew axis (unit), desired frame
    double angle = 0.0;              // slew angle Theta [rad]
    // Table: the chart's quintic p(tau) = sum_k poly[k-1] tau^k, k = 1..5 [rad]
    std::array<Vec3, 5> poly{Vec3::Zero(), Vec3::Zero(), Vec3::Zero(), Vec3::Zero(), Vec3::Zero()};

    /// An upper bound of |omega_d| over the segment [rad/s]: |omega| for a
    /// spin, the quintic's peak 15/8 Theta / T for a slew, 0 for a hold;
    /// for a table sum_k k |poly_k| / T, which bounds |dp/dt|, and
    /// |omega| = |J_r(p) dp/dt| <= |dp/dt|.
    double maxRate() const {
      if (kind == Kind::Spin) return omega_D.norm();
      if (kind == Kind::Slew) return 1.875 * angle / duration;  // max s' = 15/8 at tau = 1/2
      if (kind == Kind::Table) {
        double m = 0.0;
        for (int k = 0; k < 5; ++k) m += (k + 1) * poly[static_cast<std::size_t>(k)].norm();
        return m / duration;
      }
      return 0.0;
    }
  };

  /// A fixed attitude, or with omega_D != 0 a constant-rate spin from t = 0.
  static ReferenceTrajectory constant(const Mat3& R_ND0, const Vec3& omega_D);
  /// Rest-to-rest eigenaxis slew from R0 to R1 over [t_start, t_start + duration],
  /// holding before and after. Domain: duration > 0, t_start >= 0.
  static ReferenceTrajectory slew(const Mat3& R0, const Mat3& R1, double t_start, double duration);

  /// The C^2 interpolant of a profile's rows (t_k, R_k), with the rates
  /// omega_D at the rows when given (else knotRates'), one table segment per
  /// interval, then a spin at the last row's rate. R_d(t_k) = R_k exactly.
  /// Domain: >= 2 rows, t_s[0] = 0, t_s strictly increasing, R_k in SO(3),
  /// each R_k^T R_k+1 turning less than pi (the loader's profile reader
  /// refuses more than limits::kMaxProfileRowTurn), omega_D empty or one per row.
  static ReferenceTrajectory table(const std::vector<double>& t_s, const std::vector<Mat3>& R_ND,
                                   const std::vector<Vec3>& omega_D);
  /// omega_d and domega_d/dt at each row of a profile [rad/s, rad/s^2],
  /// desired frame, from the quadratic through the row and its two nearest
  /// neighbours in the chart R_k exp(p^) (second order in the spacing);
  /// with omega_D given, omega_D itself and its quadratic's slope.
  /// Domain: as table().
  struct KnotRates {
    std::vector<Vec3> omega_D, omega_dot_D;
  };
  static KnotRates knotRates(const std::vector<double>& t_s, const std::vector<Mat3>& R_ND,
                             const std::vector<Vec3>& omega_D);

  /// Builds a sequence segment by segment from R_ND0 at t = 0.
  explicit ReferenceTrajectory(const Mat3& R_ND0);
  void appendSpin(const Vec3& omega_D, double duration);
  void appendSlew(const Mat3& R_target, double duration);
  void appendHold(double duration);

  /// The reference at time t >= 0. Allocation-free; O(log segments).
  AttitudeReference at(double t) const;
  /// omega_d at the end of segment i and at the start of segment i + 1 (for the
  /// rate-continuity check) [rad/s].
  Vec3 rateAtEnd(std::size_t i) const;
  Vec3 rateAtStart(std::size_t i) const;
  /// An upper bound of |omega_d(t)| over all t [rad/s].
  double maxRate() const;
  /// The same trajectory moved rigidly in the inertial frame so that it starts
  /// at R_ND0: R_d'(t) = R_ND0 R_d(0)^T R_d(t); omega_d is unchanged.
  ReferenceTrajectory startingAt(const Mat3& R_ND0) const;

  const std::vector<Segment>& segments() const { return segs_; }
  bool isStatic() const { return maxRate() == 0.0; }
  ReferenceModel model = ReferenceModel::Sequence;  // the [desired] model it came from (a factory's, or the loader's)

 private:
  Mat3 endAttitude() const;
  double endTime() const;
  std::vector<Segment> segs_;
  Mat3 R0_ = Mat3::Identity();
};

/// Where a reference first enters or touches a cone (Assumption 2 fails).
struct ReferenceContact {
  double t = 0.0;           // [s]
  int cone = -1;            // 0-based
  double margin_deg = 0.0;  // angular margin there [deg]
};

/// Marches R_d(t) over [0, t_end], segment by segment, with steps that cannot
/// skip a contact (the margin changes at most as fast as the segment turns);
/// returns the first time the angular margin to a cone is <= tol::kReferenceStepAngle.
/// The work is bounded by the angle the reference turns, at most one turn
/// per spin segment, not by t_end or the rates. Domain: t_end >= 0.
std::optional<ReferenceContact> firstConeContact(const ReferenceTrajectory& ref, const ConeSet& cones_N,
                                                 double t_end);

}  // namespace keepout
