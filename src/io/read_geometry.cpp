// The loader's geometry: [spacecraft], [[keep_out]], the overlap check and
// the attitude tables (docs/scenario.md).

#include <Eigen/Eigenvalues>
#include <array>

#include "loader_parts.hpp"
#include "keepout/tolerances.hpp"

namespace keepout::detail {

Mat3 readInertia(const Section& sc) {
  const Mat3 I = sc.mat3("inertia");
  const double asym = (I - I.transpose()).cwiseAbs().maxCoeff();
  const double scale = I.cwiseAbs().maxCoeff();
  if (asym > tol::kInertiaSymmetry * scale)
    sc.fail("inertia", fmt::format("must be symmetric (max |I - I^T| = {:.3g} > {:.0e} max |I|)", asym,
                                   tol::kInertiaSymmetry));
  const Mat3 sym = 0.5 * (I + I.transpose());
  const Vec3 moments = Eigen::SelfAdjointEigenSolver<Mat3>(sym, Eigen::EigenvaluesOnly).eigenvalues();
  if (!(moments.minCoeff() > 0.0))
    sc.fail("inertia", fmt::format("must be positive-definite (eigenvalues {:.6g}, {:.6g}, {:.6g})", moments[0],
                                   moments[1], moments[2]));
  // Only the largest moment can break the triangle inequality. The slack is
  // the symmetry tolerance: the eigenvalues of an input symmetric to that
  // relative precision are only known to it, so a thin rod or flat plate
  // (equality) is accepted.
  if (moments[2] > (moments[0] + moments[1]) + tol::kInertiaSymmetry * moments[2])
    sc.fail("inertia", fmt::format("principal moments {:.6g}, {:.6g}, {:.6g} break the triangle inequality "
                                   "(each must be <= the sum of the other two): not a rigid body",
                                   moments[0], moments[1], moments[2]));
  return sym;
}

Vec3 readDirection(const Section& s, std::string_view k, std::vector<std::string>& warnings) {
  const Vec3 v = s.vec3(k);
  const double n = v.norm();
  if (!(n > 0.0) || !std::isfinite(n)) s.fail(k, "must be a non-zero direction");
  if (std::abs(n - 1.0) > tol::kUnitNorm)
    warnings.push_back(fmt::format("{} = {} has norm {:.10g}, not 1: normalised", s.key(k), s.shown(k), n));
  return v / n;
}

ConeSet readCones(const Section& top, const Vec3& boresight_B, std::vector<std::string>& warnings,
                  std::vector<std::string>& names) {
  ConeSet cones(boresight_B);
  const std::size_t n = top.tableCount("keep_out");
  names.clear();
  for (std::size_t i = 0; i < n; ++i) {
    const Section c = top.subAt("keep_out", i);
    const std::string name = c.string("name", fmt::format("keep_out_{}", i + 1));
    if (name.empty() || name.size() > 32 ||
        name.find_first_not_of("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789_-") != std::string::npos)
      c.fail("name", "must be 1 to 32 letters, digits, '_' or '-' (it becomes part of column names)");
    for (std::size_t j = 0; j < names.size(); ++j)
      if (names[j] == name) c.fail("name", fmt::format("is already the name of keep_out {}: names must be unique", j + 1));
    names.push_back(name);
    const Vec3 axis_N = readDirection(c, "axis", warnings);
    const double half_deg = c.number("half_angle_deg");
    cones.add(Cone::fromAxisAngle(axis_N, half_deg * kRadPerDeg));
  }
  return cones;
}

void checkOverlaps(const Section& constraints, Scenario& s) {
  std::array<ConeOverlap, kMaxCones * (kMaxCones - 1) / 2> pairs;
  const int n = s.cones.overlaps(pairs);
  for (int k = 0; k < n; ++k) {
    const ConeOverlap& o = pairs[static_cast<std::size_t>(k)];
    const std::string text = fmt::format(
        "keep_out {} and {} overlap: axes {:.3g} deg apart {} {:.3g} + {:.3g} = {:.3g} deg (Assumption 3 fails, "
        "ERRATA E9)",
        o.i + 1, o.j + 1, o.separation / kRadPerDeg, o.separation < o.half_angle_sum ? "<" : "<=",
        s.cones[o.i].half_angle / kRadPerDeg, s.cones[o.j].half_angle / kRadPerDeg, o.half_angle_sum / kRadPerDeg);
    if (s.strict_assumption3)
      constraints.fail("strict_assumption3", text + "; set it to false to run with overlapping cones");
    s.warnings.push_back(text);
  }
  s.assumption3_holds = n == 0;
}

namespace {

Mat3 readRotationMatrix(const Section& att) {
  const Mat3 M = att.mat3("matrix");
  const double orth = so3::orthogonalityError(M);
  const double det = M.determinant();
  if (!(orth <= tol::kRotationInput && std::abs(det - 1.0) <= tol::kRotationInput))
    att.fail("matrix", fmt::format("not a rotation (||R^T R - I||_F = {:.3g}, det = {:.6g}; both must be within "
                                   "{:.0e} of a rotation)",
                                   orth, det, tol::kRotationInput));
  return so3::project(M);
}

Mat3 readQuaternion(const Section& att, std::vector<std::string>& warnings) {
  const Eigen::Vector4d q = att.quaternion("quaternion");
  const double n = q.norm();
  if (!(n > 0.0) || !std::isfinite(n)) att.fail("quaternion", "must be a non-zero [w, x, y, z]");
  if (std::abs(n - 1.0) > tol::kUnitNorm)
    warnings.push_back(
        fmt::format("{} = {} has norm {:.10g}, not 1: normalised", att.key("quaternion"), att.shown("quaternion"), n));
  return so3::fromQuaternion(Quat(q[0], q[1], q[2], q[3]));
}

}  // namespace

Mat3 readAttitude(const Section& parent, std::vector<std::string>& warnings, std::string_view key) {
  const Section att = parent.sub(key);
  if (!att.present()) {
    if (parent.entry(key).def.kind == DefaultKind::Required) parent.fail(key, requiredText(parent.entry(key)));
    att.record("rotvec", nlohmann::ordered_json::array({0.0, 0.0, 0.0}));  // the default, the identity
    return Mat3::Identity();
  }
  const int forms = att.has("rotvec") + att.has("quaternion") + att.has("matrix");
  if (forms != 1)
    parent.fail(key, "give exactly one of rotvec = [..] (rad), quaternion = [w, x, y, z], matrix = [[..], "
                     "[..], [..]] (rows)");
  if (att.has("rotvec")) return so3::exp(att.vec3("rotvec"));
  if (att.has("quaternion")) return readQuaternion(att, warnings);
  return readRotationMatrix(att);
}

}  // namespace keepout::detail
