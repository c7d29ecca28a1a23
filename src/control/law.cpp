#include <Eigen/Eigenvalues>

#include "keepout/control/law.hpp"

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

const char* toString(LawKind k) {
  switch (k) {
    case LawKind::Ftsmc: return "ftsmc";
    case LawKind::FtsmcUnconstrained: return "ftsmc-unconstrained";
    case LawKind::FtsmcTracking: return "ftsmc-tracking";
    case LawKind::KulumaniLee: return "kulumani-lee";
    case LawKind::GeometricPd: return "geometric-pd";
  }
  return "unknown";
}

bool lawFromString(std::string_view s, LawKind& out) {
  for (LawKind k : kAllLaws)
    if (s == toString(k)) {
      out = k;
      return true;
    }
  return false;
}

FtsmcConfig withFtsmcVariant(FtsmcConfig f, LawKind law) {
  f.constrained = law == LawKind::Ftsmc || law == LawKind::FtsmcTracking;
  f.tracking = law == LawKind::FtsmcTracking;
  return f;
}

Result<std::unique_ptr<AttitudeController>> makeController(const ControllerSpec& spec, const ConeSet& cones_N) {
  std::unique_ptr<AttitudeController> c;
  const bool single = spec.scalar == ScalarKind::Float;
  switch (spec.law) {
    case LawKind::Ftsmc:
    case LawKind::FtsmcUnconstrained:
    case LawKind::FtsmcTracking:
      // The variant is the law's, not the config's: a hand-built spec with
      // law = FtsmcUnconstrained runs the unconstrained law whatever its flags.
      if (single)
        c = std::make_unique<FloatController<FtsmcLaw<float>>>(
            FtsmcLaw<float>(withFtsmcVariant(spec.ftsmc, spec.law).cast<float>(), cones_N.cast<float>()));
      else
        c = std::make_unique<FtsmcController>(withFtsmcVariant(spec.ftsmc, spec.law), cones_N);
      break;
    case LawKind::KulumaniLee:
      if (single)
        c = std::make_unique<FloatController<KulumaniLeeLaw<float>>>(
            KulumaniLeeLaw<float>(spec.kulumani_lee.cast<float>(), cones_N.cast<float>()));
      else
        c = std::make_unique<KulumaniLeeController>(spec.kulumani_lee, cones_N);
      break;
    case LawKind::GeometricPd:
      if (single)
        c = std::make_unique<FloatController<GeometricPdLaw<float>>>(
            GeometricPdLaw<float>(spec.geometric_pd.cast<float>()));
      else
        c = std::make_unique<GeometricPdController>(spec.geometric_pd);
      break;
  }
  // A LawKind outside the enumerators (a cast from a bad integer) is a
  // caller's bug at the boundary, not a null law to dereference later.
  if (!c) return Error{ErrorCode::InvalidArgument, "makeController: unknown LawKind (not one of kAllLaws)"};
  c->reset();
  return c;
}

Status resolveAutoLambda(ControllerSpec& spec, const ConeSet& cones_N, const AttitudeState& x0,
                         const AttitudeReference& ref0) {
  FtsmcController ctrl(spec.ftsmc, cones_N);
  const Result<double> smallest = ctrl.smallestLambda(x0, ref0);
  if (!smallest) return smallest.error();
  spec.lambda_smallest = *smallest;
  if (spec.lambda_auto) spec.ftsmc.lambda = autoLambda(spec.lambda_smallest);
  return Status::success();
}

}  // namespace keepout
