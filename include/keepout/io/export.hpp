#pragma once
// Attitude exchange with other tools (docs/export.md): a finished run's
// attitude history as a CCSDS Attitude Ephemeris Message (AEM, CCSDS
// 504.0-B, KVN form) for STK, GMAT and other mission tools, or as a CSV of
// Basilisk-convention MRPs.
//
// Conventions. trajectory.csv holds q_NB, Hamilton, scalar first, body to
// inertial (v_N = R_NB v_B), with w >= 0.
//  * AEM: REF_FRAME_A is the scenario's inertial frame and REF_FRAME_B the
//    body, ATTITUDE_DIR = A2B, QUATERNION_TYPE = LAST. The data line is
//    (Q1, Q2, Q3, QC) = (x, y, z, w) of q_NB: the rotation that takes A's
//    axes to B's, whose direction cosine matrix maps A components to B
//    components (R_BN = R_NB^T), as CCSDS defines it.
//  * csv-mrp: sigma_BN = (x, y, z) / (1 + w) of q_NB, which is Basilisk's
//    beta_BN, so |sigma| <= 1 (the short set), and omega_BN_B [rad/s].

#include <string>
#include <vector>

#include "keepout/geometry/so3.hpp"

namespace keepout {

/// The attitude history of a run directory: its trajectory.csv's t, q and
/// omega columns, and the scenario name of its summary.json.
struct AttitudeHistory {
  std::string scenario;            // summary.json "scenario"
  std::vector<double> t_s;         // [s] from the run's start
  std::vector<Quat> q_NB;          // Hamilton, body -> inertial, w >= 0
  std::vector<Vec3> omega_BN_B;    // [rad/s], body frame
};

/// Reads dir/trajectory.csv and dir/summary.json. Throws ScenarioError
/// naming the file, the line and the column for a missing file or column,
/// a cell that is not a number, a non-unit quaternion (| |q| - 1 | > 1e-9)
/// or times that do not increase.
AttitudeHistory readAttitudeHistory(const std::string& dir);

/// An absolute UTC time, to the microsecond: "YYYY-MM-DDThh:mm:ss[.ffffff]".
struct UtcEpoch {
  long long days = 0;     // days since 1970-01-01
  double seconds = 0.0;   // [0, 86400) into the day
  /// Throws std::invalid_argument (with the accepted form) for anything else.
  static UtcEpoch parse(const std::string& text);
  /// This epoch plus dt [s], formatted "YYYY-MM-DDThh:mm:ss.ffffff".
  std::string plus(double dt) const;
};

struct AemOptions {
  std::string object_name = "SPACECRAFT";      // OBJECT_NAME
  std::string object_id = "NONE";              // OBJECT_ID
  std::string center_name = "EARTH";           // CENTER_NAME
  std::string ref_frame_a = "EME2000";         // the scenario's inertial frame N
  std::string ref_frame_b = "SC_BODY_1";       // the body frame B
  UtcEpoch epoch = UtcEpoch::parse("2000-01-01T12:00:00");  // the run's t = 0 (TIME_SYSTEM = UTC)
  std::string creation_date = "2000-01-01T12:00:00";        // CREATION_DATE (the caller passes now)
};

/// The AEM text (KVN) of the history. Quaternion components are printed
/// with 17 significant digits, so a reader recovers them to the last bit.
std::string aemText(const AttitudeHistory& h, const AemOptions& o);

/// The csv-mrp text: header "t_s,sigma_BN_1,sigma_BN_2,sigma_BN_3,omega_BN_B_1,omega_BN_B_2,omega_BN_B_3"
/// and one row per sample, in the shortest round-trip form.
std::string mrpCsvText(const AttitudeHistory& h);

}  // namespace keepout
