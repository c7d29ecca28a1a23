#include "keepout/platform.hpp"
#include "keepout/control/ftsmc.hpp"

#include <algorithm>

namespace keepout {

// Every formula below is the double law's, with its constants written as
// T(...): in double the arithmetic is the same, operation for operation.

namespace {

// The body of evaluateRho, always inlined into the update, which waits on
// it (docs/performance.md). The public evaluateRho stays an ordinary
// function, as ftsmc.hpp declares it, and calls this.
template <typename T>
KEEPOUT_ALWAYS_INLINE RhoEvalT<T> rhoAlongFlow(const FtsmcConfigT<T>& c, const SlidingTermsT<T>& t,
                                                       const Vec3T<T>& e_r, const Vec3T<T>& e_r_dot, T h,
                                                       T psi_dot) {
  const SlidingGainsT<T>& k = c.sliding;
  const T r2e = t.r2 + k.epsilon * k.epsilon;
  const T inv_sq = T(1) / std::sqrt(r2e);
  const T r2e_p2 = std::exp(T(0.5) * k.p * std::log(r2e));  // (r^2+eps^2)^(p/2)
  const T e_edot = e_r.dot(e_r_dot);                         // r dr/dt
  RhoEvalT<T> out;
  out.rho = k.beta1 * r2e_p2 + k.beta2 * t.r_pow_q + c.lambda * h * inv_sq;
  // d/dt (r^2+eps^2)^(p/2) = p (r^2+eps^2)^(p/2-1) e.edot
  // d/dt r^q = q r^(q-2) e.edot = q r^(q-1) (e.edot / r), -> 0 as r -> 0
  const T dq = t.r > tol::Precision<T>::kTinyNorm ? k.q * t.r_pow_qm1 * (e_edot / t.r) : T(0);
  const T h_dot = -psi_dot;
  out.rho_dot = k.beta1 * k.p * r2e_p2 / r2e * e_edot + k.beta2 * dq +
                c.lambda * (h_dot * inv_sq - h * e_edot * inv_sq / r2e);
  return out;
}

}  // namespace

template <typename T>
RhoEvalT<T> evaluateRho(const std::type_identity_t<FtsmcConfigT<T>>& c,
                        const std::type_identity_t<SlidingTermsT<T>>& t, const std::type_identity_t<Vec3T<T>>& e_r,
                        const std::type_identity_t<Vec3T<T>>& e_r_dot, std::type_identity_t<T> h,
                        std::type_identity_t<T> psi_dot) {
  return rhoAlongFlow<T>(c, t, e_r, e_r_dot, h, psi_dot);
}

double autoLambda(double smallest) { return std::max(kLambdaSafety * smallest, kLambdaFloor); }

template <typename T>
TrackingShiftT<T> trackingShift(const std::type_identity_t<PotentialEvalT<T>>& p,
                                const std::type_identity_t<Vec3T<T>>& e_w, const std::type_identity_t<Vec3T<T>>& nu,
                                const std::type_identity_t<Vec3T<T>>& nu_dot,
                                const std::type_identity_t<Vec3T<T>>& e_r_dot, std::type_identity_t<T> epsilon) {
  TrackingShiftT<T> k;
  // sigma = sum_i e_b,i . (nu - rho_i) - Psi_x Z and its rate, with the
  // turning axes' sums (zero when no axis turns; docs/constraints.md C7)
  // and the resizing cones' and accelerating axes' (zero without them;
  // docs/theory.md T33, T34).
  k.sigma = nu.dot(p.e_b) + p.psiRateOwnAxes();
  const Vec3T<T> e_b_dot = p.ebRate(e_w, nu) - p.psi_x * (p.K_rho - p.D);
  const Vec3T<T> omega = e_w + nu;  // the body's rate [rad/s]
  // d/dt of sum_i b_i . rho_i beyond the turning axes' terms, and Z_dot (T34)
  const T moving_rest = T(2) * p.D_rho + p.B_rho_dot + p.Z_dot_own - p.D.dot(omega);
  const T sigma_dot = k.sigma_dot = nu_dot.dot(p.e_b) + nu.dot(e_b_dot) - p.a.dot(e_w) * (p.B_rho + p.Z) -
                      p.psi_x * (p.KT_rho.dot(omega) - p.rho_J_rho + omega.dot(p.b_x_rho) + moving_rest);
  const T n = p.e_r.squaredNorm() + epsilon * epsilon;
  const T n_dot = T(2) * p.e_r.dot(e_r_dot);
  k.kappa = (k.sigma / n) * p.e_r;
  k.kappa_dot = (k.sigma / n) * e_r_dot + ((sigma_dot * n - k.sigma * n_dot) / (n * n)) * p.e_r;
  return k;
}

template <typename T>
FtsmcLaw<T>::FtsmcLaw(const FtsmcConfigT<T>& config, const ConeSetT<T>& cones_N)
    : config_(config),
      eps_pm1_(slidingEpsPower<T>(config.sliding)),
      inertia_diagonal_(config.inertia_B.isDiagonal(T(0))),
      inertia_diag_(config.inertia_B.diagonal()),
      cones_N_(cones_N),
      cones_D_(cones_N),
      cached_R_ND_(Mat3T<T>::Identity()) {}

template <typename T>
Status FtsmcLaw<T>::setCones(const ConeSetT<T>& cones_N, T t) {
  const Status shape = sameConeShape<T>(cones_N_, cones_N, t);
  if (!shape) return shape;
  cones_N_.setConesFrom(cones_N);  // the same shape: the cones alone, not the set's capacity
  cones_t_ = t;
  cache_valid_ = false;  // cones_D_ is formed again at the next update
  return Status::success();
}

template <typename T>
KEEPOUT_ALWAYS_INLINE const ConeSetT<T>& FtsmcLaw<T>::conesInDesired(const Mat3T<T>& R_ND, T t) {
  // One comparison of R_ND per update decides both the cones' frame and
  // whether R_d = I.
  if (!cache_valid_ || R_ND != cached_R_ND_) {
    cached_R_ND_ = R_ND;
    R_ND_identity_ = R_ND == Mat3T<T>::Identity();
    if (!cones_N_.moving()) cones_D_ = cones_N_.inFrame(R_ND);
    cache_valid_ = true;
  }
  // The axes turn: a new set at every instant, from the instant the cones hold at (T35).
  if (cones_N_.moving()) cones_D_.setAtTimeInFrame(cones_N_, t - cones_t_, R_ND);
  return cones_D_;
}

namespace {

// S |S|^(p1-1) and S |S|^(q1-1) with one shared logarithm; both vanish at S = 0.
// |S|^x = exp((x/2) ln |S|^2), as slidingTerms takes |e_r|^x: the square root
// (for the test alone) runs beside the logarithm instead of before it, since
// the law's chain of dependent calls is its time (docs/performance.md, "Where
// the time goes now").
template <typename T>
void reachingTerms(const Vec3T<T>& S, T p1, T q1, Vec3T<T>& s_p1, Vec3T<T>& s_q1) {
  const T n2 = S.squaredNorm();
  if (!(std::sqrt(n2) > tol::Precision<T>::kTinyNorm)) {
    s_p1.setZero();
    s_q1.setZero();
    return;
  }
  const T l2 = std::log(n2);  // ln |S|^2
  s_p1 = std::exp(T(0.5) * (p1 - T(1)) * l2) * S;
  s_q1 = std::exp(T(0.5) * (q1 - T(1)) * l2) * S;
}

template <typename T>
T switching(T s, T phi) {
  if (phi > T(0)) return std::clamp(s / phi, T(-1), T(1));
  return static_cast<T>((s > T(0)) - (s < T(0)));
}

}  // namespace

template <typename T>
ControlOutputT<T> FtsmcLaw<T>::update(const AttitudeStateT<T>& x, const AttitudeReferenceT<T>& ref, T t) {
  using Vec = Vec3T<T>;
  ControlOutputT<T> out;
  ControlDiagnosticsT<T>& d = out.diag;
  if (!finiteInputs(x, ref, t)) {
    d.status = DomainStatus::NonFinite;
    return out;
  }
  const FtsmcConfigT<T>& c = config_;
  const ConeSetT<T>& cones_D = conesInDesired(ref.R_ND, t);
  // body -> desired; R_d = I (a regulation to the inertial frame) gives R_NB
  // itself, the product's bits, without the product.
  const Mat3T<T> R_DB = R_ND_identity_ ? x.R_NB : Mat3T<T>(ref.R_ND.transpose() * x.R_NB);
  const Vec wd_B = R_DB.transpose() * ref.omega_DN_D;
  const Vec wd_dot_B = R_DB.transpose() * ref.omega_dot_DN_D;  // R_e^T dw_d/dt: the tracking shift's and the feed's
  const Vec e_w = x.omega_BN_B - wd_B;
  d.e_w = e_w;
  d.tr_Re = R_DB.trace();

  const PotentialEvalT<T> pot =
      evaluatePotential<T>(R_DB, cones_D, c.alpha, c.constrained, true);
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
  if (!(d.h > T(0))) {
    d.status = DomainStatus::PsiMaxReached;
    return out;
  }

  // The paper's law: de_r/dt = J e_w and dPsi/dt = e_w . e_r, exact for a
  // constant R_d only (ERRATA E7). ftsmc-tracking adds the moving-axes terms.
  Vec e_r_dot = pot.erRate(e_w);
  T psi_dot = e_w.dot(pot.e_r);
  TrackingShiftT<T> shift;
  if (c.tracking) {
    const Vec& nu = wd_B;  // R_e^T omega_d
    e_r_dot += pot.erRateAxes(nu) + pot.erRateOwnAxes();
    const Vec nu_dot = nu.cross(e_w) + wd_dot_B;
    shift = trackingShift<T>(pot, e_w, nu, nu_dot, e_r_dot, c.tracking_epsilon);
    psi_dot += shift.sigma;
  }
  d.e_r_dot = e_r_dot;
  const SlidingTermsT<T> st = slidingTerms<T>(pot.e_r, c.sliding, eps_pm1_);
  const Vec S = slidingVariable<T>(e_w, st, c.sliding) + shift.kappa;
  d.S = S;

  const RhoEvalT<T> rho = rhoAlongFlow<T>(c, st, pot.e_r, e_r_dot, d.h, psi_dot);
  d.rho = rho.rho;
  d.rho_dot = rho.rho_dot;
  d.gamma = c.tau_bar_d + std::max(-rho.rho_dot, T(0));  // [-rho rho_dot]_+ / rho, rho > 0

  Vec s_p1, s_q1;
  reachingTerms(S, c.p1, c.q1, s_p1, s_q1);
  const Vec sgn(switching(S.x(), c.boundary_layer), switching(S.y(), c.boundary_layer),
                switching(S.z(), c.boundary_layer));

  const Vec& w = x.omega_BN_B;
  // The three inertia products of eq. (control_law) share one:
  //   - I e_w^ R_e^T w_d + I R_e^T dw_d/dt - I (beta1 M_p + beta2 M_q) de_r/dt
  const Vec sliding_rate = st.rateAlong(e_r_dot, c.sliding) + shift.kappa_dot;
  const Vec feed = wd_dot_B - e_w.cross(wd_B) - sliding_rate;
  // A principal-axes inertia multiplies by its diagonal: the same bits as
  // the full product for finite inputs (its other entries are exact zeros).
  const Vec Iw = inertia_diagonal_ ? Vec(inertia_diag_.cwiseProduct(w)) : Vec(c.inertia_B * w);
  const Vec I_feed = inertia_diagonal_ ? Vec(inertia_diag_.cwiseProduct(feed)) : Vec(c.inertia_B * feed);
  out.tau_B = w.cross(Iw) + I_feed - c.beta4 * s_q1 - c.beta3 * s_p1 - d.gamma * sgn;
  if (!out.tau_B.allFinite()) {
    d.status = DomainStatus::NonFinite;
    out.tau_B.setZero();
  }
  return out;
}

template <typename T>
DomainStatus FtsmcLaw<T>::smallestLambda(const AttitudeStateT<T>& x, const AttitudeReferenceT<T>& ref,
                                         T& lambda_smallest) {
  if (!finiteInputs(x, ref, T(0))) return DomainStatus::NonFinite;
  const Mat3T<T> R_DB = ref.R_ND.transpose() * x.R_NB;
  const Vec3T<T> e_w = x.omega_BN_B - R_DB.transpose() * ref.omega_DN_D;
  const PotentialEvalT<T> pot =
      evaluatePotential<T>(R_DB, conesInDesired(ref.R_ND, cones_t_), config_.alpha, config_.constrained, config_.tracking);
  if (pot.status != DomainStatus::Ok) return pot.status;
  const T h = config_.psi_max - pot.psi;
  if (!(h > T(0))) return DomainStatus::PsiMaxReached;
  const SlidingGainsT<T>& k = config_.sliding;
  const SlidingTermsT<T> st = slidingTerms<T>(pot.e_r, k, eps_pm1_);
  Vec3T<T> S_vec = slidingVariable<T>(e_w, st, k);
  if (config_.tracking) {
    const Vec3T<T> nu = R_DB.transpose() * ref.omega_DN_D;
    S_vec += trackingShift<T>(pot, e_w, nu, Vec3T<T>::Zero(), Vec3T<T>::Zero(), config_.tracking_epsilon).kappa;
  }
  const T S = S_vec.norm();
  const T r2e = st.r2 + k.epsilon * k.epsilon;
  const T rho_free = k.beta1 * std::pow(r2e, T(0.5) * k.p) + k.beta2 * st.r_pow_q;
  const T lambda = std::max(T(0), (S - rho_free) * std::sqrt(r2e) / h);
  // A finite state can still overflow it (a huge rate, or h at the edge of
  // the subnormals): reported as such, never an infinite lambda (fuzz_capi found it).
  if (!std::isfinite(lambda)) return DomainStatus::NonFinite;
  lambda_smallest = lambda;
  return DomainStatus::Ok;
}

namespace {

// The refusal of smallestLambda for each status outside the domain, as the
// scenario loader reports it (a static string per status: nothing allocates).
Error startRefusal(DomainStatus s) {
  switch (s) {
    case DomainStatus::PsiMaxReached:
      return {ErrorCode::InvalidArgument, "Psi(R_e(0)) >= psi_max: raise controller.psi_max"};
    case DomainStatus::Antipodal:
      return {ErrorCode::InvalidArgument, "initial state outside the admissible set: antipodal"};
    case DomainStatus::InsideCone:
      return {ErrorCode::InvalidArgument, "initial state outside the admissible set: inside_cone"};
    case DomainStatus::NonFinite:
      return {ErrorCode::InvalidArgument, "initial state outside the admissible set: non_finite"};
    case DomainStatus::Ok: break;
  }
  return {ErrorCode::InvalidArgument, "initial state outside the admissible set: unknown"};
}

}  // namespace

Result<double> FtsmcController::smallestLambda(const AttitudeState& x, const AttitudeReference& ref) {
  double lambda = 0.0;
  const DomainStatus s = law_.smallestLambda(x, ref, lambda);
  if (s != DomainStatus::Ok) return startRefusal(s);
  return lambda;
}

// The two scalars of the control path (docs/precision.md).
template class FtsmcLaw<double>;
template class FtsmcLaw<float>;
#define KEEPOUT_FTSMC_INSTANTIATE(T)                                                                          \
  template RhoEvalT<T> evaluateRho<T>(const FtsmcConfigT<T>&, const SlidingTermsT<T>&, const Vec3T<T>&,      \
                                      const Vec3T<T>&, T, T);                                                 \
  template TrackingShiftT<T> trackingShift<T>(const PotentialEvalT<T>&, const Vec3T<T>&, const Vec3T<T>&,    \
                                              const Vec3T<T>&, const Vec3T<T>&, T);
KEEPOUT_FTSMC_INSTANTIATE(double)
KEEPOUT_FTSMC_INSTANTIATE(float)
#undef KEEPOUT_FTSMC_INSTANTIATE

}  // namespace keepout
