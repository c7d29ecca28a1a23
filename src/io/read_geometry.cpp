// The loader's geometry: [spacecraft], [[keep_out]], the overlap check and
// the attitude tables (docs/scenario.md).

#include <Eigen/Eigenvalues>
#include <array>

#include "loader_parts.hpp"
#include "keepout/simulation/checked.hpp"
#include "keepout/tolerances.hpp"

namespace keepout::detail {

Mat3 readInertia(const Section& sc) {
  const Mat3 I = sc.mat3("inertia");
  const double asym = (I - I.transpose()).cwiseAbs().maxCoeff();
  const double scale = I.cwiseAbs().maxCoeff();
  if (asym > tol::kInertiaSymmetry * scale)
    sc.fail("inertia", fmt::format("must be symmetric (max |I - I^T| = {:.3g} > {:.0e} max |I|)", asym,
                                   tol::kInertiaSymmetry));
  Mat3 sym = 0.5 * (I + I.transpose());  // not const: returned by move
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

namespace {

/// A name of a sensor or a constraint: it becomes part of column names.
std::string readName(const Section& t, std::string_view kind, std::size_t i, std::vector<std::string>& taken,
                     std::string_view among) {
  std::string name = t.string("name", fmt::format("{}_{}", kind, i + 1));  // not const: returned by move
  if (name.empty() || name.size() > 32 ||
      name.find_first_not_of("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789_-") != std::string::npos)
    t.fail("name", "must be 1 to 32 letters, digits, '_' or '-' (it becomes part of column names)");
  for (const std::string& other : taken)
    if (other == name) t.fail("name", fmt::format("is already the name of another {}: names must be unique", among));
  taken.push_back(name);
  return name;
}

}  // namespace

int readSensorRef(const Section& c, const std::vector<std::string>& sensors) {
  const std::string ref = c.string("sensor", sensors.front());
  for (std::size_t k = 0; k < sensors.size(); ++k)
    if (sensors[k] == ref) return static_cast<int>(k);
  std::string known;
  for (const std::string& n : sensors) known += (known.empty() ? "" : ", ") + n;
  c.fail("sensor", fmt::format("is not a sensor; the sensors are: {}", known));
}

void readConstraints(const Section& top, Scenario& s) {
  const Section sc = top.sub("spacecraft");
  const std::size_t n_sensors = top.tableCount("sensor");
  s.sensor_names.clear();
  s.cone_names.clear();
  if (n_sensors == 0) {
    if (!sc.has("boresight"))
      sc.fail("boresight", "required: give spacecraft.boresight = [x, y, z] (body frame), or [[sensor]] tables");
    s.cones = checked(ConeSet::withBoresight(readDirection(sc, "boresight", s.warnings)));
    s.sensor_names.push_back("boresight");
  } else {
    if (sc.has("boresight"))
      sc.fail("boresight", "give either spacecraft.boresight (one sensor) or [[sensor]] tables, not both");
    for (std::size_t k = 0; k < n_sensors; ++k) {
      const Section t = top.subAt("sensor", k);
      readName(t, "sensor", k, s.sensor_names, "sensor");
      const Vec3 g_B = readDirection(t, "boresight", s.warnings);
      if (k == 0)
        s.cones = checked(ConeSet::withBoresight(g_B));
      else
        checked(s.cones.addSensor(g_B));
    }
  }
  const std::size_t n_out = top.tableCount("keep_out"), n_in = top.tableCount("keep_in");
  if (n_out + n_in > static_cast<std::size_t>(kMaxCones))
    top.failAs("keep_in", fmt::format("{} tables", n_in),
               fmt::format("{} keep_out and {} keep_in tables: at most {} constraints in all", n_out, n_in, kMaxCones));
  for (const ConstraintKind kind : {ConstraintKind::KeepOut, ConstraintKind::KeepIn}) {
    const char* key = toString(kind);
    for (std::size_t i = 0; i < (kind == ConstraintKind::KeepOut ? n_out : n_in); ++i) {
      const Section c = top.subAt(key, i);
      readName(c, key, i, s.cone_names, "constraint (keep_out or keep_in)");
      const int sensor = readSensorRef(c, s.sensor_names);
      const double half_rad = c.number("half_angle_deg") * kRadPerDeg;
      const bool body = c.has("body");
      if (body) readBody(c, s, s.cones.size(), half_rad);
      else if (!c.has("axis"))
        c.fail("axis", "required: give axis = [x, y, z] (inertial frame), or body = \"sun\", \"moon\" or \"earth\"");
      // A body cone's axis is the sky's (placeBodies, once every cone is read).
      const Vec3 axis_N = body ? Vec3::UnitX() : readDirection(c, "axis", s.warnings);
      Cone cone =
          checked(kind == ConstraintKind::KeepIn ? Cone::keepIn(axis_N, half_rad) : Cone::fromAxisAngle(axis_N, half_rad));
      if (!body) cone.axis_rate = c.vec3("axis_rate");
      checked(s.cones.add(cone, sensor));
    }
  }
  placeBodies(s);
}

void checkOverlaps(const Section& constraints, Scenario& s) {
  std::array<ConeOverlap, kMaxCones * (kMaxCones - 1) / 2> pairs;
  const int n = s.cones.overlaps(pairs);
  for (int k = 0; k < n; ++k) {
    const ConeOverlap& o = pairs[static_cast<std::size_t>(k)];
    const Cone& a = s.cones[o.i];
    const Cone& b = s.cones[o.j];
    const auto deg = [](double r) { return r / kRadPerDeg; };
    std::string text;
    if (a.kind == ConstraintKind::KeepOut && b.kind == ConstraintKind::KeepOut) {
      // "keep_out 1 and 2", "keep_out sun and moon"
      const std::size_t cut = std::string("keep_out ").size();
      text = fmt::format("keep_out {} and {} overlap: axes {:.3g} deg apart {} {:.3g} + {:.3g} = {:.3g} deg",
                         constraintLabel(s, o.i).substr(cut), constraintLabel(s, o.j).substr(cut), deg(o.separation), o.separation < o.half_angle_sum ? "<" : "<=",
                         deg(a.half_angle), deg(b.half_angle), deg(o.half_angle_sum));
    } else {
      // In the keep-out forms (constraints/cone.hpp) a keep-in zone is the
      // cone around -y of pi - theta: the pair's closures meet where a
      // keep-out cone reaches the zone's edge, and two zones on one sensor
      // always do (their admissible set has corners).
      const int in = a.kind == ConstraintKind::KeepIn ? o.i : o.j;
      const int other = in == o.i ? o.j : o.i;
      const Cone& z = s.cones[in];
      const Cone& c = s.cones[other];
      const Vec3 za = z.zoneAxis(), ca = c.zoneAxis();
      const double sep = angleBetween(za, ca);
      text = c.kind == ConstraintKind::KeepOut
                 ? fmt::format("{} reaches the edge of {}: axes {:.3g} deg apart + {:.3g} >= {:.3g} deg", constraintLabel(s, other),
                               constraintLabel(s, in), deg(sep), deg(c.half_angle), deg(z.zoneHalfAngle()))
                 : fmt::format("{} and {} are both keep-in zones of sensor {}: the admissible set has edges that meet",
                               constraintLabel(s, in), constraintLabel(s, other), sensorName(s, z.sensor));
    }
    text += " (Assumption 3 fails, ERRATA E9)";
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
