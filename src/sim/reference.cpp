#include "keepout/simulation/reference.hpp"

#include <numbers>
#include <algorithm>
#include <cassert>
#include <cmath>
#include <limits>
#include <utility>

#include "keepout/tolerances.hpp"

namespace keepout {

namespace {

// The quintic s(tau) = 10 tau^3 - 15 tau^4 + 6 tau^5 and its first two
// derivatives with respect to tau; s(0) = 0, s(1) = 1, s', s'' = 0 at both ends.
struct Quintic {
  double s, ds, dds;
};
Quintic quintic(double tau) {
  const double t2 = tau * tau, t3 = t2 * tau;
  return {t3 * (10.0 - 15.0 * tau + 6.0 * t2), 30.0 * t2 * (1.0 - tau) * (1.0 - tau), 60.0 * tau * (1.0 - tau) * (1.0 - 2.0 * tau)};
}

// The segment's reference at local time s in [0, duration] (or beyond, for
// the last segment's extension).
AttitudeReference evalSegment(const ReferenceTrajectory::Segment& g, double s, bool last) {
  AttitudeReference r;
  switch (g.kind) {
    case ReferenceTrajectory::Kind::Spin:
      // A constant reference is a spin at zero rate: R_start * exp(0) is
      // R_start exactly, without the exp and the product every step.
      r.R_ND = g.omega_D.isZero(0.0) ? g.R_start : Mat3(g.R_start * so3::exp(s * g.omega_D));
      r.omega_DN_D = g.omega_D;
      break;
    case ReferenceTrajectory::Kind::Slew: {
      const double tau = std::clamp(s / g.duration, 0.0, 1.0);
      const Quintic q = quintic(tau);
      r.R_ND = g.R_start * so3::exp((g.angle * q.s) * g.axis);
      const bool moving = s < g.duration || !last;
      r.omega_DN_D = moving ? Vec3((g.angle * q.ds / g.duration) * g.axis) : Vec3::Zero();
      r.omega_dot_DN_D = moving ? Vec3((g.angle * q.dds / (g.duration * g.duration)) * g.axis) : Vec3::Zero();
      break;
    }
    case ReferenceTrajectory::Kind::Hold: r.R_ND = g.R_start; break;
    case ReferenceTrajectory::Kind::Table: {
      // p(tau) and its tau-derivatives by Horner, then dp/dt = p_tau / T and
      // d2p/dt2 = p_tautau / T^2; omega = J_r(p) dp/dt and its derivative.
      const double tau = std::clamp(s / g.duration, 0.0, 1.0);
      Vec3 p = Vec3::Zero(), dp = Vec3::Zero(), ddp = Vec3::Zero();
      for (int k = 5; k >= 1; --k) {
        const Vec3& c = g.poly[static_cast<std::size_t>(k - 1)];
        if (k >= 2) ddp = ddp * tau + double(k * (k - 1)) * c;
        dp = dp * tau + double(k) * c;
        p = p * tau + c;
      }
      p *= tau;
      dp /= g.duration;
      ddp /= g.duration * g.duration;
      r.R_ND = tau == 0.0 ? g.R_start : Mat3(g.R_start * so3::exp(p));  // the row itself, exactly
      r.omega_DN_D = so3::rightJacobian(p, dp);
      r.omega_dot_DN_D = so3::rightJacobian(p, ddp) + so3::rightJacobianRate(p, dp);
      break;
    }
  }
  return r;
}

// The quadratic y(s) = alpha s + beta s^2 through (0, 0), (sa, ya), (sb, yb):
// the derivatives at 0 of the nearest three rows. Domain: sa, sb != 0, sa != sb.
struct Quadratic {
  Vec3 alpha, beta;
};
Quadratic quadraticThrough(double sa, const Vec3& ya, double sb, const Vec3& yb) {
  const Vec3 beta = (yb / sb - ya / sa) / (sb - sa);
  return {ya / sa - beta * sa, beta};
}

// The two rows nearest row k whose quadratic gives row k's derivatives:
// its neighbours, or the next two (previous two) at the ends.
std::pair<std::size_t, std::size_t> stencil(std::size_t k, std::size_t n) {
  if (k == 0) return {1, 2};
  if (k + 1 == n) return {n - 3, n - 2};
  return {k - 1, k + 1};
}

Mat3 segmentEnd(const ReferenceTrajectory::Segment& g) { return evalSegment(g, g.duration, false).R_ND; }

}  // namespace

const char* toString(ReferenceModel m) {
  switch (m) {
    case ReferenceModel::Constant: return "constant";
    case ReferenceModel::Spin: return "spin";
    case ReferenceModel::Slew: return "slew";
    case ReferenceModel::Sequence: return "sequence";
    case ReferenceModel::Table: return "table";
  }
  return "sequence";
}

bool referenceModelFromString(std::string_view s, ReferenceModel& out) {
  for (ReferenceModel m : {ReferenceModel::Constant, ReferenceModel::Spin, ReferenceModel::Slew,
                           ReferenceModel::Sequence, ReferenceModel::Table})
    if (s == toString(m)) {
      out = m;
      return true;
    }
  return false;
}

ReferenceTrajectory::ReferenceTrajectory(const Mat3& R_ND0) : R0_(R_ND0) {}

ReferenceTrajectory ReferenceTrajectory::constant(const Mat3& R_ND0, const Vec3& omega_D) {
  ReferenceTrajectory r(R_ND0);
  r.model = omega_D.isZero(0.0) ? ReferenceModel::Constant : ReferenceModel::Spin;
  r.appendSpin(omega_D, std::numeric_limits<double>::infinity());
  return r;
}

ReferenceTrajectory::KnotRates ReferenceTrajectory::knotRates(const std::vector<double>& t_s,
                                                             const std::vector<Mat3>& R_ND,
                                                             const std::vector<Vec3>& omega_D) {
  const std::size_t n = t_s.size();
  KnotRates k;
  k.omega_D.resize(n);
  k.omega_dot_D.resize(n);
  if (n == 2) {  // one interval: the constant rate that joins the rows
    const Vec3 w = omega_D.empty() ? Vec3(so3::log(R_ND[0].transpose() * R_ND[1]) / (t_s[1] - t_s[0])) : Vec3::Zero();
    for (std::size_t i = 0; i < 2; ++i) {
      k.omega_D[i] = omega_D.empty() ? w : omega_D[i];
      k.omega_dot_D[i] = omega_D.empty() ? Vec3::Zero() : Vec3((omega_D[1] - omega_D[0]) / (t_s[1] - t_s[0]));
    }
    return k;
  }
  for (std::size_t i = 0; i < n; ++i) {
    const auto [a, b] = stencil(i, n);
    const double sa = t_s[a] - t_s[i], sb = t_s[b] - t_s[i];
    if (omega_D.empty()) {
      // In the chart R_i exp(p^), p(0) = 0: omega = dp/dt and
      // domega/dt = d2p/dt2 there (J_r(0) = I and its rate term vanishes).
      const Quadratic q = quadraticThrough(sa, so3::log(R_ND[i].transpose() * R_ND[a]), sb,
                                           so3::log(R_ND[i].transpose() * R_ND[b]));
      k.omega_D[i] = q.alpha;
      k.omega_dot_D[i] = 2.0 * q.beta;
    } else {
      // omega_DN_D's components: their derivative is domega_d/dt in D.
      k.omega_D[i] = omega_D[i];
      k.omega_dot_D[i] = quadraticThrough(sa, omega_D[a] - omega_D[i], sb, omega_D[b] - omega_D[i]).alpha;
    }
  }
  return k;
}

ReferenceTrajectory ReferenceTrajectory::table(const std::vector<double>& t_s, const std::vector<Mat3>& R_ND,
                                               const std::vector<Vec3>& omega_D) {
  assert(t_s.size() >= 2 && t_s.size() == R_ND.size() && (omega_D.empty() || omega_D.size() == t_s.size()));
  assert(t_s[0] == 0.0);
  const KnotRates k = knotRates(t_s, R_ND, omega_D);
  ReferenceTrajectory r(R_ND[0]);
  r.model = ReferenceModel::Table;
  r.segs_.reserve(t_s.size());
  for (std::size_t i = 0; i + 1 < t_s.size(); ++i) {
    // The quintic Hermite in tau of the chart R_i exp(p^): p(0) = 0,
    // p'(0) = T omega_i, p''(0) = T^2 domega_i; at tau = 1, p = theta =
    // log(R_i^T R_i+1), dp/dt = J_r(theta)^-1 omega_i+1 and
    // d2p/dt2 = J_r(theta)^-1 (domega_i+1 - Jdot(theta, dp/dt)).
    Segment g;
    g.kind = Kind::Table;
    g.t_start = t_s[i];
    g.duration = t_s[i + 1] - t_s[i];
    g.R_start = R_ND[i];
    const double T = g.duration;
    const Vec3 theta = so3::log(R_ND[i].transpose() * R_ND[i + 1]);
    const Vec3 v = so3::dexpInvRight(theta, k.omega_D[i + 1]);
    const Vec3 a = so3::dexpInvRight(theta, k.omega_dot_D[i + 1] - so3::rightJacobianRate(theta, v));
    const Vec3 d1 = T * k.omega_D[i], d2 = (0.5 * T * T) * k.omega_dot_D[i];
    // What the cubic and higher terms must add at tau = 1, in tau units.
    const Vec3 P = theta - d1 - d2, V = T * v - d1 - 2.0 * d2, A = (T * T) * a - 2.0 * d2;
    g.poly = {d1, d2, 10.0 * P - 4.0 * V + 0.5 * A, -15.0 * P + 7.0 * V - A, 6.0 * P - 3.0 * V + 0.5 * A};
    r.segs_.push_back(g);
  }
  // After the last row: a spin at its rate, from the row itself.
  Segment end;
  end.kind = Kind::Spin;
  end.t_start = t_s.back();
  end.duration = std::numeric_limits<double>::infinity();
  end.R_start = R_ND.back();
  end.omega_D = k.omega_D.back();
  r.segs_.push_back(end);
  return r;
}

ReferenceTrajectory ReferenceTrajectory::slew(const Mat3& R0, const Mat3& R1, double t_start, double duration) {
  ReferenceTrajectory r(R0);
  r.model = ReferenceModel::Slew;
  if (t_start > 0.0) r.appendHold(t_start);
  r.appendSlew(R1, duration);
  return r;
}

Mat3 ReferenceTrajectory::endAttitude() const { return segs_.empty() ? R0_ : segmentEnd(segs_.back()); }

double ReferenceTrajectory::endTime() const {
  return segs_.empty() ? 0.0 : segs_.back().t_start + segs_.back().duration;
}

void ReferenceTrajectory::appendSpin(const Vec3& omega_D, double duration) {
  Segment g;
  g.kind = Kind::Spin;
  g.t_start = endTime();
  g.duration = duration;
  g.R_start = endAttitude();
  g.omega_D = omega_D;
  segs_.push_back(g);
}

void ReferenceTrajectory::appendSlew(const Mat3& R_target, double duration) {
  Segment g;
  g.kind = Kind::Slew;
  g.t_start = endTime();
  g.duration = duration;
  g.R_start = endAttitude();
  const Vec3 phi = so3::log(g.R_start.transpose() * R_target);
  g.angle = phi.norm();
  g.axis = g.angle > 0.0 ? Vec3(phi / g.angle) : Vec3::UnitX();
  segs_.push_back(g);
}

void ReferenceTrajectory::appendHold(double duration) {
  Segment g;
  g.kind = Kind::Hold;
  g.t_start = endTime();
  g.duration = duration;
  g.R_start = endAttitude();
  segs_.push_back(g);
}

AttitudeReference ReferenceTrajectory::at(double t) const {
  if (segs_.empty()) {
    AttitudeReference r;
    r.R_ND = R0_;
    return r;
  }
  // The last segment that starts at or before t (the first one before it
  // starts): a binary search, since a profile has a segment per row.
  const auto after = std::upper_bound(segs_.begin() + 1, segs_.end(), t,
                                      [](double x, const Segment& g) { return x < g.t_start; });
  const std::size_t i = static_cast<std::size_t>(after - segs_.begin()) - 1;
  return evalSegment(segs_[i], std::max(0.0, t - segs_[i].t_start), i + 1 == segs_.size());
}

Vec3 ReferenceTrajectory::rateAtEnd(std::size_t i) const {
  return evalSegment(segs_[i], segs_[i].duration, false).omega_DN_D;
}

Vec3 ReferenceTrajectory::rateAtStart(std::size_t i) const { return evalSegment(segs_[i], 0.0, false).omega_DN_D; }

double ReferenceTrajectory::maxRate() const {
  double m = 0.0;
  for (const Segment& g : segs_) m = std::max(m, g.maxRate());
  return m;
}

ReferenceTrajectory ReferenceTrajectory::startingAt(const Mat3& R_ND0) const {
  const Mat3 Q = R_ND0 * R0_.transpose();
  ReferenceTrajectory r = *this;
  r.R0_ = R_ND0;
  for (Segment& g : r.segs_) g.R_start = Q * g.R_start;
  return r;
}

std::optional<ReferenceContact> firstConeContact(const ReferenceTrajectory& ref, const ConeSet& cones_N,
                                                 double t_end) {
  if (cones_N.empty()) return std::nullopt;
  const double tol = tol::kReferenceStepAngle;
  // Turning axes (docs/constraints.md, C7) move each margin at most their
  // rate more: the march takes the sum, and evaluates the cones at time t.
  const bool turning = cones_N.moving();
  const double axis_rate = cones_N.maxAxisRate();  // [rad/s]
  const auto marginAt = [&](const Mat3& R_ND, double t, int& which) {
    return turning ? cones_N.atTime(t).minAngularMargin(R_ND, &which) : cones_N.minAngularMargin(R_ND, &which);
  };
  // The reference's own segments; a constant reference among turning axes
  // gets one hold over the run instead.
  std::vector<ReferenceTrajectory::Segment> hold_only;
  const std::vector<ReferenceTrajectory::Segment>& segs = ref.segments().empty() ? hold_only : ref.segments();
  if (segs.empty()) {
    int which = -1;
    const double m = marginAt(ref.at(0.0).R_ND, 0.0, which);
    if (m <= tol) return ReferenceContact{0.0, which, m * 180.0 / std::numbers::pi};
    if (!turning) return std::nullopt;
    ReferenceTrajectory::Segment hold;
    hold.kind = ReferenceTrajectory::Kind::Hold;
    hold.R_start = ref.at(0.0).R_ND;
    hold.duration = t_end;
    hold_only.push_back(hold);
  }
  for (std::size_t i = 0; i < segs.size(); ++i) {
    const ReferenceTrajectory::Segment& g = segs[i];
    if (g.t_start > t_end) break;
    const bool last = i + 1 == segs.size();
    // The march runs in the segment's local time s, so that a segment of
    // 1e-300 s late in a long run is still resolved. It covers the part of
    // the segment inside [0, t_end]; a spin repeats after 2 pi/|omega|, so
    // one turn covers it however long it lasts (not among turning axes);
    // a hold or a finished slew is one attitude (or, among turning axes,
    // one attitude for the rest of the run).
    const bool open_ended = last && (g.kind == ReferenceTrajectory::Kind::Spin || turning);
    double s_end = std::min(open_ended ? t_end - g.t_start : g.duration, t_end - g.t_start);
    const double rate = g.maxRate() + axis_rate;  // bounds the margins' rates over the segment [rad/s]
    if (g.kind == ReferenceTrajectory::Kind::Spin && rate > 0.0 && !turning) s_end = std::min(s_end, 2.0 * std::numbers::pi / rate);
    if (!(rate > 0.0)) s_end = 0.0;
    for (double s = 0.0;;) {
      int which = -1;
      const double m = marginAt(evalSegment(g, s, last).R_ND, g.t_start + s, which);
      if (m <= tol) return ReferenceContact{g.t_start + s, which, m * 180.0 / std::numbers::pi};
      if (s >= s_end) break;
      // The margin is 1-Lipschitz in the boresight's and the axis's angles,
      // which move at most `rate` rad/s together: it stays above tol for
      // (m - tol)/rate seconds. Each step turns them by at least tol, so a
      // segment takes at most (its turn angle)/tol steps, whatever its
      // duration.
      s = std::min(s + std::max(m - tol, tol) / rate, s_end);
    }
  }
  return std::nullopt;
}

}  // namespace keepout
