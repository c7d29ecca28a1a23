// keepout._core, the law at given states: evaluate (the simulator's law at a
// batch of states), the per-cone margins, admissibility, and the potential
// alone for explicit cones. Each loops over its batch in C++ with the GIL
// released; a single state is a batch of one.

#include <pybind11/stl.h>

#include <algorithm>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "_bind.hpp"
#include "_bind_arrays.hpp"
#include "keepout/constraints/cone.hpp"
#include "keepout/control/law.hpp"
#include "keepout/dynamics/actuator.hpp"
#include "keepout/potential/potential.hpp"
#include "keepout/simulation/checked.hpp"
#include "keepout/tolerances.hpp"

namespace keepout::bind {

namespace {

/// Which of evaluate's law quantities a law defines; the others are NaN.
/// psi, psi_x, psi_y, e_r, e_w, tr_Re and the torque are every law's.
struct LawQuantities {
  bool S = false;        // the sliding variable (kulumani-lee: its update law's error e_W + c e_R)
  bool barrier = false;  // the paper's rho barrier on ||S|| (rho, rho_dot, gamma, h), e_r_dot, and J of its e_r
};

LawQuantities quantitiesOf(LawKind law) {
  switch (law) {
    case LawKind::Ftsmc:
    case LawKind::FtsmcUnconstrained:
    case LawKind::FtsmcTracking: return {true, true};
    case LawKind::KulumaniLee: return {true, false};
    case LawKind::GeometricPd: return {false, false};
  }
  return {};
}

/// The scenario's law at N states (R_NB [N,3,3], omega_BN_B [N,3]) with the
/// reference at t [N]: the law makeController builds for the simulator, at
/// its initial internal state (kulumani-lee: delta_hat = 0), plus for the
/// ftsmc laws the Jacobian J of e_r. Law quantities are NaN where the status
/// is not "ok" or the law does not define them (quantitiesOf); the torque is
/// zero where the status is not "ok" (what the law commands).
py::dict evaluateBatch(const CoreScenario& c, const InArray& R, const InArray& omega, const InArray& t) {
  const py::ssize_t n = batchSize(R, {3, 3}, "R");
  if (batchSize(omega, {3}, "omega") != n) throw py::value_error("omega must have as many rows as R");
  if (t.ndim() != 1 || t.shape(0) != n) throw py::value_error("t must have shape (N,)");
  OutArray psi = outArray(n, {}), psi_x = outArray(n, {}), psi_y = outArray(n, {}), tr = outArray(n, {});
  OutArray rho = outArray(n, {}), rho_dot = outArray(n, {}), gamma = outArray(n, {}), h = outArray(n, {});
  OutArray e_r = outArray(n, {3}), e_r_dot = outArray(n, {3}), e_w = outArray(n, {3}), S = outArray(n, {3});
  OutArray tau = outArray(n, {3}), tau_app = outArray(n, {3}), J = outArray(n, {3, 3});
  py::array_t<std::int64_t> cone(n);
  std::vector<DomainStatus> status(static_cast<std::size_t>(n));
  const double *pR = R.data(), *pw = omega.data(), *pt = t.data();
  double *o_psi = psi.mutable_data(), *o_psix = psi_x.mutable_data(), *o_psiy = psi_y.mutable_data(),
         *o_tr = tr.mutable_data(), *o_rho = rho.mutable_data(), *o_rhod = rho_dot.mutable_data(),
         *o_gam = gamma.mutable_data(), *o_h = h.mutable_data(), *o_er = e_r.mutable_data(),
         *o_erd = e_r_dot.mutable_data(), *o_ew = e_w.mutable_data(), *o_S = S.mutable_data(),
         *o_tau = tau.mutable_data(), *o_taua = tau_app.mutable_data(), *o_J = J.mutable_data();
  std::int64_t* o_cone = cone.mutable_data();
  {
    py::gil_scoped_release nogil;
    const Scenario& sc = c.sc;
    const LawQuantities has = quantitiesOf(sc.controller.law);
    // The simulator's factory: the same law, gains and cones, reset. update()
    // leaves the law's internal state alone, so every item of the batch sees
    // the initial one and a batch equals the items evaluated one by one.
    const std::unique_ptr<AttitudeController> law = checked(makeController(sc.controller, sc.cones));
    for (py::ssize_t k = 0; k < n; ++k) {
      const AttitudeState x{matAt(pR + 9 * k), vecAt(pw + 3 * k)};
      const AttitudeReference ref = sc.referenceAt(pt[k]);
      const ControlOutput u = law->update(x, ref, pt[k]);
      const ControlDiagnostics& d = u.diag;
      const bool ok = d.status == DomainStatus::Ok;
      status[static_cast<std::size_t>(k)] = d.status;
      o_cone[k] = d.cone;
      o_tr[k] = d.tr_Re;
      putVec(o_ew + 3 * k, d.e_w);
      putVec(o_tau + 3 * k, u.tau_B);
      bool clipped = false;
      putVec(o_taua + 3 * k, saturate(u.tau_B, sc.actuator, clipped));  // the simulator's actuator
      o_psi[k] = ok ? d.psi : kNaN;
      o_psix[k] = ok ? d.psi_x : kNaN;
      o_psiy[k] = ok ? d.psi_y : kNaN;
      if (ok)
        putVec(o_er + 3 * k, d.e_r);
      else
        putNaN(o_er + 3 * k, 3);
      if (ok && has.S)
        putVec(o_S + 3 * k, d.S);
      else
        putNaN(o_S + 3 * k, 3);
      if (ok && has.barrier) {
        const Mat3 R_DB = ref.R_ND.transpose() * x.R_NB;
        const FtsmcConfig& f = sc.controller.ftsmc;
        const PotentialEval pot = evaluatePotential(R_DB, sc.cones.inFrame(ref.R_ND), f.alpha, f.constrained, true);
        o_rho[k] = d.rho;
        o_rhod[k] = d.rho_dot;
        o_gam[k] = d.gamma;
        o_h[k] = d.h;
        putVec(o_erd + 3 * k, d.e_r_dot);
        putMat(o_J + 9 * k, pot.J_er_wrt_dR());
      } else {
        o_rho[k] = o_rhod[k] = o_gam[k] = o_h[k] = kNaN;
        putNaN(o_erd + 3 * k, 3);
        putNaN(o_J + 9 * k, 9);
      }
    }
  }
  py::dict out;
  out["status"] = statusList(status);
  out["cone"] = cone;
  out["tr_Re"] = tr;
  out["psi"] = psi;
  out["psi_x"] = psi_x;
  out["psi_y"] = psi_y;
  out["e_r"] = e_r;
  out["J"] = J;
  out["e_r_dot"] = e_r_dot;
  out["e_w"] = e_w;
  out["S"] = S;
  out["rho"] = rho;
  out["rho_dot"] = rho_dot;
  out["gamma"] = gamma;
  out["h"] = h;
  out["tau"] = tau;
  out["tau_applied"] = tau_app;
  return out;
}

/// Per-cone margins at N attitudes R_NB [N,3,3]: angular [deg] and cos units.
py::dict marginsBatch(const CoreScenario& c, const InArray& R) {
  const py::ssize_t n = batchSize(R, {3, 3}, "R");
  const ConeSet& cones = c.sc.cones;
  const py::ssize_t nc = cones.size();
  OutArray deg = outArray(n, {nc}), cosm = outArray(n, {nc}), mindeg = outArray(n, {});
  const double* pR = R.data();
  double *o_deg = deg.mutable_data(), *o_cos = cosm.mutable_data(), *o_min = mindeg.mutable_data();
  {
    py::gil_scoped_release nogil;
    for (py::ssize_t k = 0; k < n; ++k) {
      const Mat3 Rk = matAt(pR + 9 * k);
      double best = INFINITY;
      for (int i = 0; i < nc; ++i) {
        const double a = cones.angularMargin(i, Rk) * kRadToDeg;  // as the simulator's margin_i_deg
        o_deg[k * nc + i] = a;
        o_cos[k * nc + i] = cones.margin(i, Rk);
        best = std::isnan(a) || std::isnan(best) ? kNaN : std::min(best, a);  // NaN in R stays NaN
      }
      o_min[k] = nc > 0 ? best : kNaN;
    }
  }
  py::dict out;
  out["deg"] = deg;
  out["cos"] = cosm;
  out["min_deg"] = mindeg;
  return out;
}

/// Admissible: every cone margin m_i > 0 (cos units, the numbers of
/// marginsBatch; turning axes taken at t) and R_e = R_ND(t)^T R not
/// antipodal (s^2 > tol::kMinS2).
py::array_t<bool> admissibleBatch(const CoreScenario& c, const InArray& R, const InArray& t) {
  const py::ssize_t n = batchSize(R, {3, 3}, "R");
  if (t.ndim() != 1 || t.shape(0) != n) throw py::value_error("t must have shape (N,)");
  py::array_t<bool> out(n);
  const double *pR = R.data(), *pt = t.data();
  bool* o = out.mutable_data();
  {
    py::gil_scoped_release nogil;
    const Scenario& sc = c.sc;
    for (py::ssize_t k = 0; k < n; ++k) {
      const Mat3 Rk = matAt(pR + 9 * k);
      bool ok = Rk.allFinite();
      const ConeSet cones_t = sc.cones.moving() ? sc.cones.atTime(pt[k]) : ConeSet();  // turning axes at t
      const ConeSet& cones = sc.cones.moving() ? cones_t : sc.cones;
      for (int i = 0; ok && i < cones.size(); ++i) ok = cones.margin(i, Rk) > 0.0;
      if (ok) {
        const Mat3 R_DB = sc.referenceAt(pt[k]).R_ND.transpose() * Rk;
        ok = evaluatePotential(R_DB, ConeSet(), sc.controller.ftsmc.alpha, false, false).s2 > tol::kMinS2;
      }
      o[k] = ok;
    }
  }
  return out;
}

/// The potential alone at N error attitudes R_e [N,3,3] for explicit cones
/// (axes [K,3] in the desired frame, half-angles [K] in deg, keep_in [K]
/// flags, boresights [K,3] in the body frame: each cone's sensor).
py::dict potentialBatch(const InArray& R_DB, const InArray& axes, const InArray& half_deg,
                        const py::array_t<std::int64_t, py::array::c_style | py::array::forcecast>& keep_in,
                        const InArray& boresights, double alpha, bool barrier) {
  const py::ssize_t n = batchSize(R_DB, {3, 3}, "R_e");
  const py::ssize_t nc = batchSize(axes, {3}, "cone axes");
  if (half_deg.ndim() != 1 || half_deg.shape(0) != nc)
    throw py::value_error("need one half_angle_deg per cone axis");
  if (keep_in.ndim() != 1 || keep_in.shape(0) != nc) throw py::value_error("need one kind per cone axis");
  if (batchSize(boresights, {3}, "boresights") != nc) throw py::value_error("need one boresight per cone axis");
  if (nc > kMaxCones) throw py::value_error("at most " + std::to_string(kMaxCones) + " constraints are supported");
  if (!(alpha > 0.0) || !std::isfinite(alpha)) throw py::value_error("alpha must be a finite number > 0");
  // One sensor per distinct boresight, in order of first use.
  ConeSet cones = nc > 0 ? checked(ConeSet::withBoresight(vecAt(boresights.data()))) : ConeSet();
  std::vector<Vec3> seen;
  for (py::ssize_t i = 0; i < nc; ++i) {
    const double hd = half_deg.data()[i];
    if (!(hd > 0.0 && hd < 180.0)) throw py::value_error("half_angle_deg must be in (0, 180) deg");
    const Vec3 g = vecAt(boresights.data() + 3 * i);
    const auto at = std::find(seen.begin(), seen.end(), g);
    int sensor = static_cast<int>(at - seen.begin());
    if (at == seen.end()) {
      if (seen.size() >= static_cast<std::size_t>(kMaxSensors))
        throw py::value_error("at most " + std::to_string(kMaxSensors) + " distinct boresights are supported");
      sensor = seen.empty() ? 0 : checked(cones.addSensor(g));  // sensor 0 is the set's own
      seen.push_back(g);
    }
    const Vec3 axis = vecAt(axes.data() + 3 * i);
    checked(cones.add(
        checked(keep_in.data()[i] ? Cone::keepIn(axis, hd * kDegToRad) : Cone::fromAxisAngle(axis, hd * kDegToRad)),
        sensor));
  }
  OutArray psi = outArray(n, {}), psi_x = outArray(n, {}), psi_y = outArray(n, {}), s2 = outArray(n, {});
  OutArray e_r = outArray(n, {3}), e_b = outArray(n, {3}), J = outArray(n, {3, 3});
  py::array_t<std::int64_t> worst(n);
  std::vector<DomainStatus> status(static_cast<std::size_t>(n));
  const double* pR = R_DB.data();
  double *o_psi = psi.mutable_data(), *o_psix = psi_x.mutable_data(), *o_psiy = psi_y.mutable_data(),
         *o_s2 = s2.mutable_data(), *o_er = e_r.mutable_data(), *o_eb = e_b.mutable_data(), *o_J = J.mutable_data();
  std::int64_t* o_w = worst.mutable_data();
  {
    py::gil_scoped_release nogil;
    for (py::ssize_t k = 0; k < n; ++k) {
      const PotentialEval p = evaluatePotential(matAt(pR + 9 * k), cones, alpha, barrier, true);
      status[static_cast<std::size_t>(k)] = p.status;
      o_w[k] = p.worst_cone;
      o_s2[k] = p.s2;
      if (p.status == DomainStatus::Ok) {
        o_psi[k] = p.psi;
        o_psix[k] = p.psi_x;
        o_psiy[k] = p.psi_y;
        putVec(o_er + 3 * k, p.e_r);
        putVec(o_eb + 3 * k, p.e_b);
        putMat(o_J + 9 * k, p.J_er_wrt_dR());
      } else {
        o_psi[k] = o_psix[k] = o_psiy[k] = kNaN;
        putNaN(o_er + 3 * k, 3);
        putNaN(o_eb + 3 * k, 3);
        putNaN(o_J + 9 * k, 9);
      }
    }
  }
  py::dict out;
  out["status"] = statusList(status);
  out["worst_cone"] = worst;
  out["s2"] = s2;
  out["psi"] = psi;
  out["psi_x"] = psi_x;
  out["psi_y"] = psi_y;
  out["e_r"] = e_r;
  out["e_b"] = e_b;
  out["J"] = J;
  return out;
}

}  // namespace

void bindEvaluate(py::module_& m) {
  m.def("evaluate", &evaluateBatch, py::arg("scenario"), py::arg("R"), py::arg("omega"), py::arg("t"));
  m.def("margins", &marginsBatch, py::arg("scenario"), py::arg("R"));
  m.def("admissible", &admissibleBatch, py::arg("scenario"), py::arg("R"), py::arg("t"));
  m.def("potential", &potentialBatch, py::arg("R_e"), py::arg("axes"), py::arg("half_angle_deg"), py::arg("keep_in"),
        py::arg("boresights"), py::arg("alpha"), py::arg("barrier"));
}

}  // namespace keepout::bind
