// The backup filter on moving cones (docs/safety.md, S10). Oracles: the
// terminal set's invariance by simulation with an adversarial disturbance;
// the rows against central differences of h in omega; the constraint itself
// along closed loops of a rigid body (RK4 here), with and without the
// filter; and a start that no torque saves, reported not viable.

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <numbers>
#include <random>

#include "keepout/control/backup_filter.hpp"

namespace keepout {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kDeg = kPi / 180.0;

// The prototype's microsatellite in a 500 km orbit: the star tracker +z,
// the Earth's limb + 15 deg turning about +z (the orbit normal), the Sun 45
// deg at 25 deg elevation, the Moon 20 deg; harbours +-z.
struct LeoSky {
  Mat3 J = Vec3(8.0, 10.0, 12.0).asDiagonal();  // [kg*m^2]
  BrakingEnvelope env{Vec3::Constant(0.01), 2e-4, false};
  ConeSet cones;
  BackupFilterConfig cfg;
  double orbit_rate = 0.0;  // [rad/s]

  explicit LeoSky(double earth_rate = -1.0) {
    const double mu = 398600.4418, R_E = 6378.137, a = R_E + 500.0;
    orbit_rate = earth_rate >= 0.0 ? earth_rate : std::sqrt(mu / (a * a * a));
    cones = *ConeSet::withBoresight(Vec3::UnitZ());
    Cone earth = *Cone::fromAxisAngle(-Vec3::UnitX(), std::asin(R_E / a) + 15.0 * kDeg);
    earth.axis_rate = Vec3(0.0, 0.0, orbit_rate);
    (void)cones.add(earth);
    (void)cones.add(*Cone::fromAxisAngle(Vec3(std::cos(25 * kDeg), 0.0, std::sin(25 * kDeg)), 45.0 * kDeg));
    (void)cones.add(*Cone::fromAxisAngle(Vec3(0.2, 0.95, 0.24).normalized(), 20.0 * kDeg));
    cfg.harbours_N = {Vec3::UnitZ(), -Vec3::UnitZ(), Vec3::Zero(), Vec3::Zero()};
    cfg.n_harbours = 2;
  }
  BackupFilter filter() const {
    Result<BackupFilter> f = BackupFilter::make(cfg, cones, J, env);
    if (!f.ok()) {
      ADD_FAILURE() << f.error().message;
      std::abort();  // every test below needs the filter
    }
    return *f;
  }
};

double minMargin(const ConeSet& cones, const Mat3& R, double t) { return cones.atTime(t).minAngularMargin(R); }

// The plant: R' = R w^, J w' = u + d - w x J w, one RK4 step.
void plantStep(const Mat3& J, AttitudeState& x, const Vec3& u, const Vec3& d, double h) {
  const Mat3 Ji = J.inverse();
  Eigen::Quaterniond q(x.R_NB);
  const auto f = [&](const Eigen::Quaterniond& qq, const Vec3& w, Eigen::Vector4d& dq, Vec3& dw) {
    const Eigen::Quaterniond r = qq * Eigen::Quaterniond(0.0, w.x(), w.y(), w.z());
    dq = 0.5 * r.coeffs();
    dw = Ji * (u + d - w.cross(J * w));
  };
  const auto add = [](const Eigen::Quaterniond& qq, const Eigen::Vector4d& dq, double k) {
    return Eigen::Quaterniond(Eigen::Vector4d(qq.coeffs() + k * dq));
  };
  Eigen::Vector4d k1, k2, k3, k4;
  Vec3 a1, a2, a3, a4;
  const Vec3 w = x.omega_BN_B;
  f(q, w, k1, a1);
  f(add(q, k1, h / 2), w + a1 * h / 2, k2, a2);
  f(add(q, k2, h / 2), w + a2 * h / 2, k3, a3);
  f(add(q, k3, h), w + a3 * h, k4, a4);
  q = add(q, k1 + 2 * k2 + 2 * k3 + k4, h / 6).normalized();
  x.R_NB = q.toRotationMatrix();
  x.omega_BN_B = w + (a1 + 2 * a2 + 2 * a3 + a4) * (h / 6);
}

Mat3 randomRotation(std::mt19937_64& rng) {
  std::normal_distribution<double> n01;
  return Eigen::Quaterniond(n01(rng), n01(rng), n01(rng), n01(rng)).normalized().toRotationMatrix();
}

TEST(BackupFilter, TerminalSetIsInvariantUnderTheBackupWithTheWorstDisturbance) {
  const LeoSky s;
  const BackupFilter f = s.filter();
  const BackupTerminalSet& S = f.terminal();
  const BackupFilterConfig& c = s.cfg;
  const Vec3 g = Vec3::UnitZ(), dH = Vec3::UnitZ();
  const Mat3 Ji = s.J.inverse();
  // pi_H as S10 states it, here from the formula, not the library's code.
  const auto V = [&](const AttitudeState& x) {
    const Vec3 b = x.R_NB.transpose() * dH;
    return 0.5 * x.omega_BN_B.squaredNorm() + c.k_p * (1.0 - g.dot(b)) - S.eps * x.omega_BN_B.dot(g.cross(b));
  };
  std::mt19937_64 rng(33);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  int tested = 0;
  double worst_ratio = 0.0, worst_torque = 0.0;
  for (int attempt = 0; tested < 200 && attempt < 100000; ++attempt) {
    AttitudeState x;
    const Vec3 axis = Vec3(u01(rng) - 0.5, u01(rng) - 0.5, 0.0).normalized();
    x.R_NB = Eigen::AngleAxisd(c.terminal_half_angle * std::sqrt(u01(rng)), axis).toRotationMatrix() *
             Eigen::AngleAxisd(2 * kPi * u01(rng), Vec3::UnitZ()).toRotationMatrix();
    x.omega_BN_B = S.rate_peak * Vec3(u01(rng) - 0.5, u01(rng) - 0.5, u01(rng) - 0.5) * 2.0;
    if (!(V(x) <= S.c_T) || V(x) < 0.5 * S.c_T) continue;  // states of S, near its boundary
    ++tested;
    for (int k = 0; k < 1200; ++k) {  // 600 s
      const Vec3 b = x.R_NB.transpose() * dH, e = g.cross(b), w = x.omega_BN_B;
      const Vec3 raw = w.cross(s.J * w) + s.J * (c.k_p * e - c.k_d * w);
      worst_torque = std::max(worst_torque, raw.norm() / (c.saturation_knee * f.backupTorqueBound()));
      // The disturbance that raises V fastest: along J^-T (w - eps e).
      const Vec3 dir = Ji.transpose() * (w - S.eps * e);
      const Vec3 d = dir.norm() > 0 ? Vec3(s.env.disturbance_bound * dir.normalized()) : Vec3::Zero();
      plantStep(s.J, x, raw, d, 0.5);
      worst_ratio = std::max(worst_ratio, V(x) / S.c_T);
      ASSERT_LE(V(x), S.c_T * (1.0 + 1e-9)) << "state " << tested << " left S at step " << k;
      ASSERT_LE(std::acos(std::clamp((x.R_NB * g).dot(dH), -1.0, 1.0)), c.terminal_half_angle + 1e-9);
    }
  }
  EXPECT_EQ(tested, 200);
  EXPECT_LE(worst_torque, 1.0);  // unsaturated in S, as make() proved
  EXPECT_GT(worst_ratio, 0.5);   // the walk reached near the boundary
}

TEST(BackupFilter, RowsMatchFiniteDifferencesOfTheBarrierInOmega) {
  const LeoSky s;
  const BackupFilter f = s.filter();
  std::mt19937_64 rng(5);
  std::normal_distribution<double> n01;
  int compared = 0;
  for (int trial = 0; trial < 40; ++trial) {
    AttitudeState x;
    x.R_NB = randomRotation(rng);
    x.omega_BN_B = 0.003 * Vec3(n01(rng), n01(rng), n01(rng));
    const double t = 100.0 * trial;
    const BackupFilter::Evaluation ev = f.evaluate(0, x, t);
    for (int i = 0; i <= s.cones.size(); ++i) {
      const std::size_t ui = static_cast<std::size_t>(i);
      if (std::abs(ev.h_i[ui]) > 1.0) continue;
      Vec3 fd;
      const double dw = 1e-7;
      for (int k = 0; k < 3; ++k) {
        AttitudeState xp = x, xm = x;
        xp.omega_BN_B[k] += dw;
        xm.omega_BN_B[k] -= dw;
        fd[k] = (f.evaluate(0, xp, t).h_i[ui] - f.evaluate(0, xm, t).h_i[ui]) / (2 * dw);
      }
      const BackupFilter::Evaluation evp = f.evaluate(0, x, t);
      if (evp.steps != ev.steps) continue;  // the early stop moved: h jumps there
      EXPECT_LE((ev.dh_domega[ui] - fd).norm(), 1e-4 * fd.norm() + 1e-6)
          << "trial " << trial << " term " << i << " rows " << ev.dh_domega[ui].transpose() << " fd "
          << fd.transpose();
      ++compared;
    }
  }
  EXPECT_GE(compared, 40);
}

struct LoopResult {
  double min_margin = 1e9;  // [rad]
  bool viable = false, settled = false;
};

// 600 s at 2 Hz of a cone-blind PD to a target 5 deg from -n, with or
// without the filter; the plant in 10 RK4 steps per period, the slowly
// turning disturbance of norm d_bar.
LoopResult closedLoop(const LeoSky& s, AttitudeState x, double t0, bool filtered) {
  BackupFilter f = s.filter();
  const Vec3 g = Vec3::UnitZ(), target = Vec3(0.08, 0.03, -1.0).normalized();
  LoopResult r;
  double t_settle = -1.0;
  const double Tc = 0.5;
  for (int k = 0; k < 1200; ++k) {
    const double t = t0 + k * Tc;
    const Vec3 e = g.cross(x.R_NB.transpose() * target), w = x.omega_BN_B;
    const Vec3 un = (w.cross(s.J * w) + s.J * (0.02 * e - 0.25 * w)).cwiseMax(-0.01).cwiseMin(0.01);
    Vec3 u = un;
    if (filtered) {
      const BackupStep st = f.apply(x, un, t);
      if (k == 0) r.viable = st.viable;
      u = st.tau_B;
      EXPECT_TRUE((u.cwiseAbs().array() <= 0.01 + 1e-12).all());
    }
    for (int j = 0; j < 10; ++j) {
      const double tj = t + j * Tc / 10;
      const Vec3 d = s.env.disturbance_bound * Vec3(std::sin(0.01 * tj), std::cos(0.013 * t), 0.5).normalized();
      plantStep(s.J, x, u, d, Tc / 10);
      r.min_margin = std::min(r.min_margin, minMargin(s.cones, x.R_NB, tj + Tc / 10));
    }
    const double err = std::acos(std::clamp((x.R_NB * g).dot(target), -1.0, 1.0));
    if (err > 0.5 * kDeg) t_settle = -1.0; else if (t_settle < 0.0) t_settle = t - t0;
  }
  r.settled = t_settle >= 0.0;
  return r;
}

TEST(BackupFilter, ClosedLoopKeepsEveryMovingConeFromViableStartsAndSettles) {
  const LeoSky s;
  std::mt19937_64 rng(7);
  std::normal_distribution<double> n01;
  int viable = 0, violated_unfiltered = 0;
  double worst_filtered = 1e9;  // over the viable starts [rad]
  for (int run = 0; run < 20; ++run) {
    AttitudeState x;
    double t0 = 0.0;
    for (;;) {  // a start at least 2 deg from every cone
      x.R_NB = randomRotation(rng);
      x.omega_BN_B = 0.002 * Vec3(n01(rng), n01(rng), n01(rng));
      t0 = std::uniform_real_distribution<double>(0.0, 86400.0)(rng);
      if (minMargin(s.cones, x.R_NB, t0) > 2 * kDeg) break;
    }
    const LoopResult with = closedLoop(s, x, t0, true);
    const LoopResult without = closedLoop(s, x, t0, false);
    violated_unfiltered += without.min_margin <= 0.0;
    if (!with.viable) continue;
    ++viable;
    worst_filtered = std::min(worst_filtered, with.min_margin);
    EXPECT_GT(with.min_margin, 0.0) << "run " << run << " violated by " << -with.min_margin / kDeg << " deg";
    EXPECT_TRUE(with.settled) << "run " << run;
  }
  std::printf("backup filter: %d/20 viable, worst margin %.3f deg; without it %d/20 violate\n", viable,
              worst_filtered / kDeg, violated_unfiltered);
  EXPECT_GE(viable, 18);
  EXPECT_GE(violated_unfiltered, 3);  // the same starts without the filter: the test tests the filter
}

TEST(BackupFilter, StartThatNoTorqueSavesIsReportedNotViable) {
  // The Earth's limb sweeps at 0.05 rad/s; the body, at rest 3 deg ahead of
  // its edge, can gain at most 1e-3 rad/s^2: the edge arrives in a minute.
  LeoSky s(0.05);
  s.cones = *ConeSet::withBoresight(Vec3::UnitZ());
  Cone earth = *Cone::fromAxisAngle(-Vec3::UnitX(), 60 * kDeg);
  earth.axis_rate = Vec3(0.0, 0.0, 0.05);
  (void)s.cones.add(earth);
  s.cfg.n_harbours = 1;
  BackupFilter f = s.filter();
  AttitudeState x;  // the boresight 63 deg from the Earth's axis, in its path
  const Vec3 b = Eigen::AngleAxisd(63 * kDeg, Vec3::UnitZ()) * Vec3(-1.0, 0.0, 0.0);
  x.R_NB = Eigen::Quaterniond::FromTwoVectors(Vec3::UnitZ(), b).toRotationMatrix();
  ASSERT_GT(minMargin(s.cones, x.R_NB, 0.0), 2 * kDeg);
  const BackupStep st = f.apply(x, Vec3::Zero(), 0.0);
  EXPECT_FALSE(st.viable);
  EXPECT_TRUE(st.backup_used);
  EXPECT_LT(st.h, 0.0);
  // The report is honest: the filtered loop does violate.
  double worst = 1e9;
  for (int k = 0; k < 240; ++k) {
    const BackupStep sk = f.apply(x, Vec3::Zero(), 0.5 * k);
    for (int j = 0; j < 10; ++j) {
      plantStep(s.J, x, sk.tau_B, Vec3::Zero(), 0.05);
      worst = std::min(worst, minMargin(s.cones, x.R_NB, 0.5 * k + 0.05 * (j + 1)));
    }
  }
  EXPECT_LT(worst, 0.0);
}

TEST(BackupFilter, HarbourCheckBoundsTheMarginOverASpan) {
  const double theta = 80 * kDeg, rate = 1e-3;
  const auto earth = [&](double t) {
    ConeMotion m;
    m.axis = Vec3(std::cos(rate * t), std::sin(rate * t), 0.3).normalized();
    m.half_angle = theta;
    return m;
  };
  // The normal +z: the angle to the axis is constant, acos(0.3 / |.|).
  const double exact = std::acos(0.3 / std::sqrt(1.09)) - theta;
  const HarbourCheck up = checkHarbour(Vec3::UnitZ(), ConstraintKind::KeepOut, earth, 0.0, 6000.0, 10.0, rate);
  ASSERT_TRUE(up.complete);
  EXPECT_NEAR(up.clearance, exact - 0.5 * rate * 10.0, 1e-12);
  // A direction in the plane the axis sweeps: the axis reaches it.
  const HarbourCheck in = checkHarbour(Vec3::UnitY(), ConstraintKind::KeepOut, earth, 0.0, 6000.0, 10.0, rate);
  EXPECT_LT(in.clearance, 0.0);
  const HarbourCheck long_span = checkHarbour(Vec3::UnitZ(), ConstraintKind::KeepOut, earth, 0.0, 1e9, 1.0, rate);
  EXPECT_FALSE(long_span.complete);
}

TEST(BackupFilter, RefusesWhatItCannotProve) {
  LeoSky s;
  s.cfg.n_harbours = 0;
  EXPECT_FALSE(BackupFilter::make(s.cfg, s.cones, s.J, s.env).ok());
  s.cfg.n_harbours = 2;
  s.cfg.k_p = 1.0;  // S then asks for far more torque than the box has
  s.cfg.k_d = 2.0;
  EXPECT_FALSE(BackupFilter::make(s.cfg, s.cones, s.J, s.env).ok());
  s.cfg = LeoSky().cfg;
  s.cfg.horizon = 241.0;  // not a whole number of 4 s steps
  EXPECT_FALSE(BackupFilter::make(s.cfg, s.cones, s.J, s.env).ok());
  s.cfg = LeoSky().cfg;
  s.env.disturbance_bound = 5e-3;  // V cannot decrease against it in S
  s.cfg.terminal_half_angle = 0.01;
  EXPECT_FALSE(BackupFilter::make(s.cfg, s.cones, s.J, s.env).ok());
}

}  // namespace
}  // namespace keepout
