#pragma once
// The paper's gain and time bounds, computed in exactly one place.
//
//   alpha_1*(delta) = sum_i [ 2 sqrt(6) / (3 delta) + ln(delta / (1 + cos theta_i)) ]   Thm 1(ii)
//   alpha_2*(delta) = sum_i 4 ((1 + cos theta_i) delta + 2 sin^2 theta_i) / delta^2     Thm 1(iii)
//   T_r = 2/(d1 (1-p1)) + 2/(d2 (q1-1)),  d1 = 2^((p1+1)/2) beta3 / l,
//         d2 = 2^((q1+1)/2) beta4 / l,  l = lambda_min(I)                   Thm 3(i), ERRATA E2
//   T_s (Lemma 1 with k1 = beta1 (2/(alpha m))^(p+1), k2 = beta2 (2/(alpha m))^(q+1)):
//       2/(k1 (1-p)) + 2/(k2 (q-1))                                          ERRATA E10
//   T_s (as printed, eq. T_s):
//       2^((p+3)/2) / ((alpha m)^((p+1)/2) (1-p)) + 2^((q+3)/2) / ((alpha m)^((q+1)/2) (q-1))
//
// delta is the smallest margin m_i (cos units) over the cones at R_e(0) and at
// R_e = I; m of Lemma 7 is the sum over the cones of each cone's smaller margin.
// Both T_s rest on Lemma 7(i), which does not hold in general (ERRATA E10).

#include "keepout/constraints/cone.hpp"
#include "keepout/control/ftsmc.hpp"

namespace keepout {

struct PaperBounds {
  bool has_cones = false;        // without cones alpha* and T_s are not defined (NaN-free: 0 and flagged)
  double delta = 0.0;            // clearance, cos units [-]
  double m_lemma7 = 0.0;         // m of Lemma 7 [-]
  double alpha1_star = 0.0;      // [-]
  double alpha2_star = 0.0;      // [-]
  double T_r = 0.0;              // reaching-time bound [s]
  double T_s_lemma1 = 0.0;       // sliding-phase bound from Lemma 1 [s]
  double T_s_printed = 0.0;      // eq. (T_s) as printed [s]
};

/// alpha_1*(delta) for the cones of `cones`. Domain: delta > 0.
double alpha1Star(const ConeSet& cones, double delta);
/// alpha_2*(delta). Domain: delta > 0.
double alpha2Star(const ConeSet& cones, double delta);

/// All bounds for a scenario's initial and desired attitude.
/// cones_N in the inertial frame; R_NB0 the initial attitude, R_ND the desired one.
/// Domain: both attitudes admissible (every margin > 0).
PaperBounds computeBounds(const FtsmcConfig& c, const ConeSet& cones_N, const Mat3& R_NB0, const Mat3& R_ND);

}  // namespace keepout
