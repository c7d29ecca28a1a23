#pragma once
// Reference profiles from files ([desired] model = "table", docs/scenario.md
// "Reference profiles"): a CSV of the desired attitude q_ND (Hamilton,
// scalar first, desired frame D to inertial N) at increasing times from
// t = 0, with optional rates omega_DN_D.
//
//   # comment lines and blank lines are skipped
//   t, q_w, q_x, q_y, q_z[, omega_x, omega_y, omega_z]     <- the header, any order
//   0.0, 1, 0, 0, 0[, 0, 0, 0]                            <- [s], [-], [rad/s]
//
// The reader checks every row; ReferenceTrajectory::table interpolates them.

#include <string>
#include <string_view>
#include <vector>

#include "keepout/geometry/so3.hpp"

namespace keepout {

struct ReferenceProfile {
  std::vector<double> t_s;     // [s], t_s[0] = 0, strictly increasing
  std::vector<Mat3> R_ND;      // the rows' attitudes, desired -> inertial
  std::vector<Vec3> omega_D;   // [rad/s], desired frame; empty without omega columns
  std::vector<long> line;      // each row's line in the file, for messages
};

/// Parses a profile's text; `label` names it in messages. Throws
/// ScenarioError, one line naming the file, the line and the column, for:
/// a missing, unknown or repeated column (omega_x/y/z come all three or
/// not at all); a row with the wrong number of cells; a cell that is not a
/// finite number; a first t other than 0, a t that does not increase by at
/// least limits::kMinProfileRowSpacing or passes limits::kMaxProfileTime; a
/// quaternion whose norm is not 1 to tol::kRotationInput (within it, it is
/// normalised); two rows more than limits::kMaxProfileRowTurn apart; fewer
/// than 2 or more than limits::kMaxProfileRows rows; given rates that differ
/// from the rates the attitudes imply (ReferenceTrajectory::knotRates) by
/// more than tol::kProfileRateMismatch of the profile's peak rate.
ReferenceProfile parseProfile(std::string_view text, const std::string& label);

/// Reads the file at path (at most limits::kMaxProfileBytes) and parses it.
/// Throws ScenarioError for a file that cannot be read or is too large.
ReferenceProfile readProfile(const std::string& path);

}  // namespace keepout
