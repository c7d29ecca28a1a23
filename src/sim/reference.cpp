#include "keepout/simulation/reference.hpp"

#include <cmath>
#include <limits>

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
  }
  return r;
}

Mat3 segmentEnd(const ReferenceTrajectory::Segment& g) { return evalSegment(g, g.duration, false).R_ND; }

}  // namespace

ReferenceTrajectory::ReferenceTrajectory(const Mat3& R_ND0) : R0_(R_ND0) {}

ReferenceTrajectory ReferenceTrajectory::constant(const Mat3& R_ND0, const Vec3& omega_D) {
  ReferenceTrajectory r(R_ND0);
  r.model = omega_D.isZero(0.0) ? "constant" : "spin";
  r.appendSpin(omega_D, std::numeric_limits<double>::infinity());
  return r;
}

ReferenceTrajectory ReferenceTrajectory::slew(const Mat3& R0, const Mat3& R1, double t_start, double duration) {
  ReferenceTrajectory r(R0);
  r.model = "slew";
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
  std::size_t i = 0;
  while (i + 1 < segs_.size() && t >= segs_[i + 1].t_start) ++i;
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
  std::vector<ReferenceTrajectory::Segment> segs = ref.segments();
  if (segs.empty()) {
    int which = -1;
    const double m = marginAt(ref.at(0.0).R_ND, 0.0, which);
    if (m <= tol) return ReferenceContact{0.0, which, m * 180.0 / M_PI};
    if (!turning) return std::nullopt;
    // A constant reference among turning axes: one hold over the run.
    ReferenceTrajectory::Segment hold;
    hold.kind = ReferenceTrajectory::Kind::Hold;
    hold.R_start = ref.at(0.0).R_ND;
    hold.duration = t_end;
    segs.push_back(hold);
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
    if (g.kind == ReferenceTrajectory::Kind::Spin && rate > 0.0 && !turning) s_end = std::min(s_end, 2.0 * M_PI / rate);
    if (!(rate > 0.0)) s_end = 0.0;
    for (double s = 0.0;;) {
      int which = -1;
      const double m = marginAt(evalSegment(g, s, last).R_ND, g.t_start + s, which);
      if (m <= tol) return ReferenceContact{g.t_start + s, which, m * 180.0 / M_PI};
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
