#include "keepout/estimation/mekf.hpp"

#include <Eigen/Eigenvalues>
#include <cassert>

namespace keepout {

Mekf::Mekf(const Mat3& R_hat_NB, const Vec3& b_hat_B, const Mat6& P0, const GyroNoise& noise)
    : R_hat_NB_(R_hat_NB), b_hat_B_(b_hat_B), P_(P0), noise_(noise) {}

Mat6 mekfTransition(const Vec3& w_B, double dt) {
  Mat6 Phi = Mat6::Identity();
  const Vec3 phi = w_B * dt;
  // exp(-w^ dt) = exp(w^ dt)^T; the integral of exp(-w^ s) over [0, dt] is
  // dt J_l(-w dt) = dt J_r(w dt), formed column by column.
  Phi.topLeftCorner<3, 3>() = so3::exp(phi).transpose();
  for (int j = 0; j < 3; ++j) Phi.block<3, 1>(0, 3 + j) = -dt * so3::rightJacobian(phi, Vec3::Unit(j));
  return Phi;
}

Mat6 mekfProcessNoise(const GyroNoise& noise, double dt) {
  const double sv2 = noise.sigma_v * noise.sigma_v, su2 = noise.sigma_u * noise.sigma_u;
  Mat6 Q = Mat6::Zero();
  Q.topLeftCorner<3, 3>() = (sv2 * dt + su2 * dt * dt * dt / 3.0) * Mat3::Identity();
  Q.topRightCorner<3, 3>() = (-0.5 * su2 * dt * dt) * Mat3::Identity();
  Q.bottomLeftCorner<3, 3>() = Q.topRightCorner<3, 3>();
  Q.bottomRightCorner<3, 3>() = (su2 * dt) * Mat3::Identity();
  return Q;
}

void Mekf::propagate(const Vec3& omega_meas_B, double dt) {
  assert(dt > 0.0 && omega_meas_B.allFinite());
  const Vec3 w = omega_meas_B - b_hat_B_;
  const Mat6 Phi = mekfTransition(w, dt);
  R_hat_NB_ = R_hat_NB_ * so3::exp(w * dt);
  P_ = Phi * P_ * Phi.transpose() + mekfProcessNoise(noise_, dt);
  P_ = 0.5 * (P_ + P_.transpose()).eval();  // symmetric to rounding, for the next update's solve
}

void Mekf::update(const Mat3& R_meas_NB, const Mat3& R_nu_B) {
  const Vec3 z = so3::log(R_hat_NB_.transpose() * R_meas_NB);  // dtheta + nu
  // H = [I 0]: H P H^T = P_aa, P H^T = P's first three columns.
  const Mat3 S = P_.topLeftCorner<3, 3>() + R_nu_B;
  const Eigen::Matrix<double, 6, 3> PHt = P_.leftCols<3>();
  const Eigen::Matrix<double, 6, 3> K = S.llt().solve(PHt.transpose()).transpose();
  const Vec6 dx = K * z;
  R_hat_NB_ = R_hat_NB_ * so3::exp(dx.head<3>());
  b_hat_B_ += dx.tail<3>();
  // Joseph form: (I - K H) P (I - K H)^T + K R_nu K^T, positive whatever K's rounding.
  Mat6 IKH = Mat6::Identity();
  IKH.leftCols<3>() -= K;
  P_ = IKH * P_ * IKH.transpose() + K * R_nu_B * K.transpose();
  P_ = 0.5 * (P_ + P_.transpose()).eval();
  // The reset R_hat exp(dtheta^) moves the error's origin; to first order
  // in dtheta it leaves P unchanged (Markley and Crassidis, 6.2.4).
}

double Mekf::attitudeNees(const Mat3& R_NB) const {
  const Vec3 e = so3::log(R_hat_NB_.transpose() * R_NB);
  return e.dot(P_.topLeftCorner<3, 3>().llt().solve(e));
}

double Mekf::attitudeSigmaMax() const {
  const Eigen::SelfAdjointEigenSolver<Mat3> eig(P_.topLeftCorner<3, 3>(), Eigen::EigenvaluesOnly);
  return std::sqrt(std::max(eig.eigenvalues().maxCoeff(), 0.0));
}

}  // namespace keepout
