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
  const Vec3 phi = (omega_meas_B - b_hat_B_) * dt;
  const Mat3 E = so3::exp(phi);
  R_hat_NB_ = R_hat_NB_ * E;
  // Phi P Phi^T + Q by blocks, with Phi = [[A, B], [0, I]] (mekfTransition):
  // the 6 x 6 products cost three times these 3 x 3 ones.
  //   P_aa' = A P_aa A^T + A P_ab B^T + B P_ba A^T + B P_bb B^T + Q_aa
  //   P_ab' = A P_ab + B P_bb + Q_ab,   P_bb' = P_bb + Q_bb
  const Mat3 A = E.transpose();
  Mat3 B;
  for (int j = 0; j < 3; ++j) B.col(j) = -dt * so3::rightJacobian(phi, Vec3::Unit(j));
  const Mat6 Q = mekfProcessNoise(noise_, dt);
  const Mat3 P_aa = P_.topLeftCorner<3, 3>(), P_ab = P_.topRightCorner<3, 3>(), P_bb = P_.bottomRightCorner<3, 3>();
  const Mat3 AP_ab = A * P_ab, BP_bb = B * P_bb;
  const Mat3 cross = AP_ab * B.transpose();
  const Mat3 aa = A * P_aa * A.transpose() + cross + cross.transpose() + BP_bb * B.transpose() + Q.topLeftCorner<3, 3>();
  const Mat3 ab = AP_ab + BP_bb + Q.topRightCorner<3, 3>();
  P_.topLeftCorner<3, 3>() = 0.5 * (aa + aa.transpose());  // symmetric to rounding, for the next update's solve
  P_.topRightCorner<3, 3>() = ab;
  P_.bottomLeftCorner<3, 3>() = ab.transpose();
  P_.bottomRightCorner<3, 3>() = P_bb + Q.bottomRightCorner<3, 3>();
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
