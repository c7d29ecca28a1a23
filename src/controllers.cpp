#include <Eigen/Eigenvalues>

#include "keepout/control/factory.hpp"

namespace keepout {

namespace {

double largestMoment(const Mat3& J) {
  return Eigen::SelfAdjointEigenSolver<Mat3>(J, Eigen::EigenvaluesOnly).eigenvalues().maxCoeff();
}

}  // namespace

KulumaniLeeConfig defaultKulumaniLeeConfig(const Mat3& inertia_B) {
  const double Jm = largestMoment(inertia_B);
  const double wn = kBaselineOmegaN;
  KulumaniLeeConfig c;
  c.inertia_B = inertia_B;
  c.G = Vec3(0.9, 1.0, 1.1);
  c.kp = Jm * wn * wn;
  c.kv = 2.0 * kBaselineZeta * wn * Jm;
  c.alpha = 5.0;
  c.c = 0.5 * wn;
  c.kd = 0.4 * c.kp;
  c.adaptive = true;
  return c;
}

GeometricPdConfig defaultGeometricPdConfig(const Mat3& inertia_B) {
  const double Jm = largestMoment(inertia_B);
  GeometricPdConfig c;
  c.inertia_B = inertia_B;
  c.kR = Jm * kBaselineOmegaN * kBaselineOmegaN;
  c.kW = 2.0 * kBaselineZeta * kBaselineOmegaN * Jm;
  return c;
}

std::unique_ptr<AttitudeController> makeController(const Scenario& sc) {
  std::unique_ptr<AttitudeController> c;
  switch (sc.law) {
    case LawKind::Ftsmc:
    case LawKind::FtsmcUnconstrained:
    case LawKind::FtsmcTracking: c = std::make_unique<FtsmcController>(sc.ftsmc, sc.cones); break;
    case LawKind::KulumaniLee: c = std::make_unique<KulumaniLeeController>(sc.kulumani_lee, sc.cones); break;
    case LawKind::GeometricPd: c = std::make_unique<GeometricPdController>(sc.geometric_pd); break;
  }
  c->reset();
  return c;
}

}  // namespace keepout
