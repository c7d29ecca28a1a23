#include "keepout/control/bounds.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <limits>

namespace keepout {

double alpha1Star(const ConeSet& cones, double delta) {
  double a = 0.0;
  for (int i = 0; i < cones.size(); ++i)
    a += 2.0 * std::sqrt(6.0) / (3.0 * delta) + std::log(delta) - cones[i].log_norm;
  return a;
}

double alpha2Star(const ConeSet& cones, double delta) {
  double a = 0.0;
  for (int i = 0; i < cones.size(); ++i) {
    const double s = std::sin(cones[i].half_angle);
    a += 4.0 * ((1.0 + cones[i].cos_half) * delta + 2.0 * s * s) / (delta * delta);
  }
  return a;
}

PaperBounds computeBounds(const FtsmcConfig& c, const ConeSet& cones_N, const Mat3& R_NB0, const Mat3& R_ND) {
  PaperBounds b;
  const double l = Eigen::SelfAdjointEigenSolver<Mat3>(c.inertia_B).eigenvalues().minCoeff();
  const double d1 = std::pow(2.0, 0.5 * (c.p1 + 1.0)) * c.beta3 / l;
  const double d2 = std::pow(2.0, 0.5 * (c.q1 + 1.0)) * c.beta4 / l;
  b.T_r = 2.0 / (d1 * (1.0 - c.p1)) + 2.0 / (d2 * (c.q1 - 1.0));

  b.has_cones = !cones_N.empty();
  if (!b.has_cones) return b;
  double delta = std::numeric_limits<double>::infinity(), m = 0.0;
  for (int i = 0; i < cones_N.size(); ++i) {
    const double mi = std::min(cones_N.margin(i, R_NB0), cones_N.margin(i, R_ND));
    delta = std::min(delta, mi);
    m += mi;
  }
  b.delta = delta;
  b.m_lemma7 = m;
  b.alpha1_star = alpha1Star(cones_N, delta);
  b.alpha2_star = alpha2Star(cones_N, delta);

  const SlidingGains& k = c.sliding;
  const double am = c.alpha * m;
  const double k1 = k.beta1 * std::pow(2.0 / am, k.p + 1.0);
  const double k2 = k.beta2 * std::pow(2.0 / am, k.q + 1.0);
  b.T_s_lemma1 = 2.0 / (k1 * (1.0 - k.p)) + 2.0 / (k2 * (k.q - 1.0));
  b.T_s_printed = std::pow(2.0, 0.5 * (k.p + 3.0)) / (std::pow(am, 0.5 * (k.p + 1.0)) * (1.0 - k.p)) +
                  std::pow(2.0, 0.5 * (k.q + 3.0)) / (std::pow(am, 0.5 * (k.q + 1.0)) * (k.q - 1.0));
  return b;
}

}  // namespace keepout
