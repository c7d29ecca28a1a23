#include "keepout/control/ftsmc.hpp"

#include <algorithm>
#include <stdexcept>

namespace keepout {

RhoEval evaluateRho(const FtsmcConfig& c, const SlidingTerms& t, const Vec3& e_r, const Vec3& e_r_dot,
                    double h, double psi_dot) {
  const SlidingGains& k = c.sliding;
  const double r2e = t.r * t.r + k.epsilon * k.epsilon;
  const double inv_sq = 1.0 / std::sqrt(r2e);
  const double r2e_p2 = std::exp(0.5 * k.p * std::log(r2e));  // (r^2+eps^2)^(p/2)
  const double e_edot = e_r.dot(e_r_dot);                      // r dr/dt
  RhoEval out;
  out.rho = k.beta1 * r2e_p2 + k.beta2 * t.r_pow_q + c.lambda * h * inv_sq;
  // d/dt (r^2+eps^2)^(p/2) = p (r^2+eps^2)^(p/2-1) e.edot
  // d/dt r^q = q r^(q-2) e.edot = q r^(q-1) (e.edot / r), -> 0 as r -> 0
  const double dq = t.r > tol::kTinyNorm ? k.q * t.r_pow_qm1 * (e_edot / t.r) : 0.0;
  const double h_dot = -psi_dot;
  out.rho_dot = k.beta1 * k.p * r2e_p2 / r2e * e_edot + k.beta2 * dq +
                c.lambda * (h_dot * inv_sq - h * e_edot * inv_sq / r2e);
  return out;
}

double autoLambda(double smallest) { return std::max(kLambdaSafety * smallest, kLambdaFloor); }

TrackingShift trackingShift(const PotentialEval& p, const Vec3& e_w, const Vec3& nu, const Vec3& nu_dot,
                            const Vec3& e_r_dot, double epsilon) {
  TrackingShift k;
  k.sigma = nu.dot(p.e_b);
  const Vec3 e_b_dot = p.J_eb_wrt_dR * e_w + p.J_eb_wrt_dy * nu;
  const double sigma_dot = nu_dot.dot(p.e_b) + nu.dot(e_b_dot);
  const double n = p.e_r.squaredNorm() + epsilon * epsilon;
  const double n_dot = 2.0 * p.e_r.dot(e_r_dot);
  k.kappa = (k.sigma / n) * p.e_r;
  k.kappa_dot = (k.sigma / n) * e_r_dot + ((sigma_dot * n - k.sigma * n_dot) / (n * n)) * p.e_r;
  return k;
}

FtsmcController::FtsmcController(const FtsmcConfig& config, const ConeSet& cones_N)
    : config_(config), cones_N_(cones_N), cones_D_(cones_N), cached_R_ND_(Mat3::Identity()) {
  inertia_inv_B_ = config_.inertia_B.inverse();
}

void FtsmcController::reset() { cache_valid_ = false; }

const ConeSet& FtsmcController::conesInDesired(const Mat3& R_ND) {
  if (!cache_valid_ || R_ND != cached_R_ND_) {
    cones_D_ = cones_N_.inFrame(R_ND);
    cached_R_ND_ = R_ND;
    cache_valid_ = true;
  }
  return cones_D_;
}

namespace {

// S |S|^(p1-1) and S |S|^(q1-1) with one shared logarithm; both vanish at S = 0.
void reachingTerms(const Vec3& S, double p1, double q1, Vec3& s_p1, Vec3& s_q1) {
  const double n = S.norm();
  if (!(n > tol::kTinyNorm)) {
    s_p1.setZero();
    s_q1.setZero();
    return;
  }
  const double ln = std::log(n);
  s_p1 = std::exp((p1 - 1.0) * ln) * S;
  s_q1 = std::exp((q1 - 1.0) * ln) * S;
}

double switching(double s, double phi) {
  if (phi > 0.0) return std::clamp(s / phi, -1.0, 1.0);
  return static_cast<double>((s > 0.0) - (s < 0.0));
}

}  // namespace

ControlOutput FtsmcController::update(const AttitudeState& x, const AttitudeReference& ref, double t) {
  ControlOutput out;
  ControlDiagnostics& d = out.diag;
  if (!finiteInputs(x, ref, t)) {
    d.status = DomainStatus::NonFinite;
    return out;
  }
  const FtsmcConfig& c = config_;
  const Mat3 R_DB = ref.R_ND.transpose() * x.R_NB;  // body -> desired
  const Vec3 wd_B = R_DB.transpose() * ref.omega_DN_D;
  const Vec3 e_w = x.omega_BN_B - wd_B;
  d.e_w = e_w;
  d.tr_Re = R_DB.trace();

  const PotentialEval pot = evaluatePotential(R_DB, conesInDesired(ref.R_ND), c.alpha, c.constrained, true);
  d.cone = pot.worst_cone;
  d.psi = pot.psi;
  d.psi_x = pot.psi_x;
  d.psi_y = pot.psi_y;
  d.e_r = pot.e_r;
  if (pot.status != DomainStatus::Ok) {
    d.status = pot.status;
    return out;
  }
  d.h = c.psi_max - pot.psi;
  if (!(d.h > 0.0)) {
    d.status = DomainStatus::PsiMaxReached;
    return out;
  }

  // The paper's law: de_r/dt = J e_w and dPsi/dt = e_w . e_r, exact for a
  // constant R_d only (ERRATA E7). ftsmc-tracking adds the moving-axes terms.
  Vec3 e_r_dot = pot.J_er_wrt_dR * e_w;
  double psi_dot = e_w.dot(pot.e_r);
  TrackingShift shift;
  if (c.tracking) {
    const Vec3& nu = wd_B;  // R_e^T omega_d
    e_r_dot += pot.J_er_wrt_dy * nu;
    const Vec3 nu_dot = nu.cross(e_w) + R_DB.transpose() * ref.omega_dot_DN_D;
    shift = trackingShift(pot, e_w, nu, nu_dot, e_r_dot, c.tracking_epsilon);
    psi_dot += shift.sigma;
  }
  d.e_r_dot = e_r_dot;
  const SlidingTerms st = slidingTerms(pot.e_r, c.sliding, true);
  const Vec3 S = slidingVariable(e_w, st, c.sliding) + shift.kappa;
  d.S = S;

  const RhoEval rho = evaluateRho(c, st, pot.e_r, e_r_dot, d.h, psi_dot);
  d.rho = rho.rho;
  d.rho_dot = rho.rho_dot;
  d.gamma = c.tau_bar_d + std::max(-rho.rho_dot, 0.0);  // [-rho rho_dot]_+ / rho, rho > 0

  Vec3 s_p1, s_q1;
  reachingTerms(S, c.p1, c.q1, s_p1, s_q1);
  const Vec3 sgn(switching(S.x(), c.boundary_layer), switching(S.y(), c.boundary_layer),
                 switching(S.z(), c.boundary_layer));

  const Mat3& I = c.inertia_B;
  const Vec3& w = x.omega_BN_B;
  const Vec3 sliding_rate =
      c.sliding.beta1 * (st.M_p * e_r_dot) + c.sliding.beta2 * (st.M_q * e_r_dot) + shift.kappa_dot;
  out.tau_B = w.cross(I * w) - I * e_w.cross(wd_B) + I * (R_DB.transpose() * ref.omega_dot_DN_D) -
              c.beta4 * s_q1 - c.beta3 * s_p1 - d.gamma * sgn - I * sliding_rate;
  if (!out.tau_B.allFinite()) {
    d.status = DomainStatus::NonFinite;
    out.tau_B.setZero();
  }
  return out;
}

double FtsmcController::smallestLambda(const AttitudeState& x, const AttitudeReference& ref) {
  double lambda = 0.0;
  const DomainStatus s = smallestLambda(x, ref, lambda);
  if (s == DomainStatus::PsiMaxReached)
    throw std::invalid_argument("Psi(R_e(0)) >= psi_max: raise controller.psi_max");
  if (s != DomainStatus::Ok)
    throw std::invalid_argument(std::string("initial state outside the admissible set: ") + toString(s));
  return lambda;
}

DomainStatus FtsmcController::smallestLambda(const AttitudeState& x, const AttitudeReference& ref,
                                             double& lambda_smallest) {
  if (!finiteInputs(x, ref, 0.0)) return DomainStatus::NonFinite;
  const Mat3 R_DB = ref.R_ND.transpose() * x.R_NB;
  const Vec3 e_w = x.omega_BN_B - R_DB.transpose() * ref.omega_DN_D;
  const PotentialEval pot =
      evaluatePotential(R_DB, conesInDesired(ref.R_ND), config_.alpha, config_.constrained, config_.tracking);
  if (pot.status != DomainStatus::Ok) return pot.status;
  const double h = config_.psi_max - pot.psi;
  if (!(h > 0.0)) return DomainStatus::PsiMaxReached;
  const SlidingGains& k = config_.sliding;
  const SlidingTerms st = slidingTerms(pot.e_r, k, false);
  Vec3 S_vec = slidingVariable(e_w, st, k);
  if (config_.tracking) {
    const Vec3 nu = R_DB.transpose() * ref.omega_DN_D;
    S_vec += trackingShift(pot, e_w, nu, Vec3::Zero(), Vec3::Zero(), config_.tracking_epsilon).kappa;
  }
  const double S = S_vec.norm();
  const double r2e = st.r * st.r + k.epsilon * k.epsilon;
  const double rho_free = k.beta1 * std::pow(r2e, 0.5 * k.p) + k.beta2 * st.r_pow_q;
  lambda_smallest = std::max(0.0, (S - rho_free) * std::sqrt(r2e) / h);
  return DomainStatus::Ok;
}

}  // namespace keepout
