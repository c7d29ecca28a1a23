#include "keepout/campaign/critical_points.hpp"

#include <numbers>
#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <algorithm>

#include "keepout/random/rng.hpp"

namespace keepout {

namespace {

// A start closer than this to the antipode (s^2 = 1 + tr R_e) is redrawn:
// the search wants interior points, and e_r is discontinuous at tr = -1.
constexpr double kStartMinS2 = 1e-6;

struct Solve {
  bool ok = false;
  Mat3 R;
  PotentialEval p;
};

// Levenberg-Marquardt on SO(3): d = -(J^T J + mu I)^-1 J^T e_r, R <- R exp(d^),
// accepted when the state stays admissible and |e_r| decreases.
Solve levenbergMarquardt(Mat3 R, const ConeSet& cones_D, double alpha, bool barrier, const CertifyOptions& o) {
  PotentialEval p = evaluatePotential(R, cones_D, alpha, barrier, true);
  double mu = 1e-6;
  for (int it = 0; it < o.max_iterations && p.status == DomainStatus::Ok; ++it) {
    if (p.e_r.norm() <= o.tolerance) return {true, R, p};
    const Mat3 J = p.J_er_wrt_dR();
    const Mat3 A = J.transpose() * J + mu * Mat3::Identity();
    const Vec3 d = -A.ldlt().solve(J.transpose() * p.e_r);
    const Mat3 R_new = so3::project(R * so3::exp(d));
    const PotentialEval p_new = evaluatePotential(R_new, cones_D, alpha, barrier, true);
    if (p_new.status == DomainStatus::Ok && p_new.e_r.norm() < p.e_r.norm()) {
      R = R_new;
      p = p_new;
      mu = std::max(mu / 3.0, 1e-12);
    } else {
      mu *= 4.0;
      if (mu > 1e12) break;
    }
  }
  return {p.status == DomainStatus::Ok && p.e_r.norm() <= o.tolerance, R, p};
}

CriticalPoint classify(const Mat3& R, const PotentialEval& p, const ConeSet& cones_D, double delta,
                       const CertifyOptions& o) {
  CriticalPoint c;
  c.R_DB = R;
  c.psi = p.psi;
  c.residual = p.e_r.norm();
  const Mat3 H = 0.5 * (p.J_er_wrt_dR() + p.J_er_wrt_dR().transpose());
  c.hessian_eigenvalues = Eigen::SelfAdjointEigenSolver<Mat3>(H).eigenvalues();
  bool degenerate = false;
  for (int k = 0; k < 3; ++k) {
    if (c.hessian_eigenvalues[k] < 0.0) ++c.index;
    if (std::abs(c.hessian_eigenvalues[k]) < o.zero_eigenvalue) degenerate = true;
  }
  static constexpr CriticalPointType kByIndex[] = {CriticalPointType::Minimum, CriticalPointType::Saddle1,
                                                   CriticalPointType::Saddle2, CriticalPointType::Maximum};
  c.type = degenerate ? CriticalPointType::Degenerate : kByIndex[c.index];
  c.in_delta_set = true;
  for (int i = 0; i < cones_D.size(); ++i) {
    c.margin[static_cast<std::size_t>(i)] = cones_D.margin(i, R);
    c.margin_deg[static_cast<std::size_t>(i)] = cones_D.angularMargin(i, R) * 180.0 / std::numbers::pi;
    if (cones_D.margin(i, R) < delta) c.in_delta_set = false;
  }
  return c;
}

// A start near cone i: a random attitude turned (minimally, about b x b')
// so that the boresight sits at a margin m, log-uniform in [1e-6, 0.3] (cos
// units), from the cone. Barrier-made critical points live next to the
// boundaries (ERRATA E6), where uniform starts rarely land for large alpha.
Mat3 boundaryStart(RunRng& rng, const ConeSet& cones_D, int i) {
  Mat3 R = rng.uniformRotation().toRotationMatrix();
  const Vec3 y = cones_D[i].axis;
  const Vec3 b = R * cones_D[i].g;
  const Vec3 n = (b - b.dot(y) * y).normalized();
  const double m = std::exp(rng.uniform(std::log(1e-6), std::log(0.3)));
  const double c = std::max(-1.0, cones_D[i].cos_half - m);
  const Vec3 b2 = c * y + std::sqrt(std::max(0.0, 1.0 - c * c)) * n;
  const Vec3 k = b.cross(b2);
  const double s = k.norm();
  if (s == 0.0) return R;
  return so3::exp((std::atan2(s, b.dot(b2)) / s) * k) * R;
}

}  // namespace

const char* toString(CriticalPointType t) {
  switch (t) {
    case CriticalPointType::Minimum: return "minimum";
    case CriticalPointType::Saddle1: return "saddle-1";
    case CriticalPointType::Saddle2: return "saddle-2";
    case CriticalPointType::Maximum: return "maximum";
    case CriticalPointType::Degenerate: return "degenerate";
  }
  return "degenerate";
}

CertifyReport certifyCriticalPoints(const ConeSet& cones_D, double alpha, bool barrier, double delta,
                                    const CertifyOptions& opt) {
  CertifyReport rep;
  rep.delta = delta;
  const PotentialEval at_identity = evaluatePotential(Mat3::Identity(), cones_D, alpha, barrier, true);
  rep.hessian_at_identity = Eigen::SelfAdjointEigenSolver<Mat3>(
                                0.5 * (at_identity.J_er_wrt_dR() + at_identity.J_er_wrt_dR().transpose()))
                                .eigenvalues();
  for (int k = 0; k < opt.starts; ++k) {
    RunRng rng(opt.seed, static_cast<std::uint64_t>(k), 0);
    Mat3 R;
    PotentialEval p0;
    // Even starts: uniform over SO(3); odd starts: next to cone (k/2 mod n).
    const bool near_cone = k % 2 == 1 && !cones_D.empty();
    do {
      R = near_cone ? boundaryStart(rng, cones_D, (k / 2) % cones_D.size())
                    : Mat3(rng.uniformRotation().toRotationMatrix());
      p0 = evaluatePotential(R, cones_D, alpha, barrier, false);
    } while (p0.status != DomainStatus::Ok || p0.s2 < kStartMinS2);
    const Solve s = levenbergMarquardt(R, cones_D, alpha, barrier, opt);
    if (!s.ok) {
      ++rep.failed;
      continue;
    }
    ++rep.converged;
    const auto same = std::find_if(rep.points.begin(), rep.points.end(), [&](const CriticalPoint& c) {
      return so3::angle(c.R_DB.transpose() * s.R) < opt.same_point_rad;
    });
    if (same != rep.points.end()) {
      ++same->hits;
      continue;
    }
    CriticalPoint c = classify(s.R, s.p, cones_D, delta, opt);
    c.hits = 1;
    rep.points.push_back(c);
  }
  std::sort(rep.points.begin(), rep.points.end(),
            [](const CriticalPoint& a, const CriticalPoint& b) { return a.psi < b.psi; });
  return rep;
}

}  // namespace keepout
