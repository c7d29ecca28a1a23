#pragma once
// Numerical certification of the potential's critical points on the
// admissible set: a deterministic multi-start Levenberg-Marquardt solve of
// e_r(R_e) = 0 on SO(3) with the analytic Jacobian J, deduplication, and
// classification by the eigenvalues of (J + J^T)/2, which at a critical point
// is the Riemannian Hessian of Psi in body-frame coordinates.

#include <cstdint>
#include <string>
#include <vector>

#include "keepout/constraints/cone.hpp"
#include "keepout/potential/potential.hpp"

namespace keepout {

struct CertifyOptions {
  int starts = 2000;          // multi-start count (deterministic from seed); half are placed next to the cones
  std::uint64_t seed = 1;
  int max_iterations = 200;   // per start
  double tolerance = 1e-12;   // converged when |e_r| <= tolerance [-]
  double same_point_rad = 1e-6;  // two solutions closer than this are one point [rad]
  double zero_eigenvalue = 1e-9; // |eigenvalue| below this: degenerate
};

/// A critical point's kind, from the signs of its Hessian's eigenvalues: its
/// index 0..3, or degenerate when an eigenvalue is within zero_eigenvalue of 0.
enum class CriticalPointType { Minimum, Saddle1, Saddle2, Maximum, Degenerate };
/// certify's spelling: minimum | saddle-1 | saddle-2 | maximum | degenerate.
const char* toString(CriticalPointType t);

struct CriticalPoint {
  Mat3 R_DB = Mat3::Identity();   // attitude error (body -> desired)
  double psi = 0.0;              // Psi [-]
  double residual = 0.0;         // |e_r| at the point [-]
  Vec3 hessian_eigenvalues = Vec3::Zero();  // ascending [-]
  int index = 0;                 // number of negative eigenvalues
  CriticalPointType type = CriticalPointType::Minimum;  // from index, or Degenerate
  std::array<double, kMaxCones> margin_deg{};  // angular margin to each cone [deg]
  std::array<double, kMaxCones> margin{};      // m_i, cos units [-]
  bool in_delta_set = false;     // every m_i >= delta (the set of Theorem 1)
  long hits = 0;                 // starts that converged here
};

struct CertifyReport {
  std::vector<CriticalPoint> points;  // sorted by Psi
  long converged = 0, failed = 0;     // starts
  double delta = 0.0;                 // clearance used for in_delta_set [-]
  Vec3 hessian_at_identity = Vec3::Zero();  // eigenvalues of sym J(I), ascending
};

/// cones_D: cone axes in the desired frame. barrier = false certifies Psi_x.
/// Domain: alpha > 0, delta > 0.
CertifyReport certifyCriticalPoints(const ConeSet& cones_D, double alpha, bool barrier, double delta,
                                    const CertifyOptions& opt);

}  // namespace keepout
