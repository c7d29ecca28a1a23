#include "keepout/io/columns.hpp"

#include <numbers>
#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <iterator>
#include <limits>
#include <memory>

#include "keepout/simulation/environment.hpp"

namespace keepout {

namespace {

/// Builds a column table in order.
template <class Row>
class Table {
 public:
  using Real = std::function<std::optional<double>(const Row&)>;
  using Defined = std::function<bool(const Row&)>;

  void real(std::string name, std::string unit, std::string description, Real get, std::string empty_when = {}) {
    Column<Row>& c = add(std::move(name), std::move(unit), std::move(description), CellKind::Real);
    c.empty_when = std::move(empty_when);
    c.real = std::move(get);
  }
  void number(std::string name, std::string unit, std::string description, double Row::*m) {
    real(std::move(name), std::move(unit), std::move(description), [m](const Row& r) { return r.*m; });
  }
  void optional(std::string name, std::string unit, std::string description, std::optional<double> Row::*m,
                std::string empty_when) {
    real(std::move(name), std::move(unit), std::move(description), [m](const Row& r) { return r.*m; },
         std::move(empty_when));
  }
  /// stem_x, stem_y, stem_z; undefined where `defined` is set and false.
  void vec3(const std::string& stem, const std::string& unit, const std::string& description, Vec3 Row::*m,
            Defined defined = {}, const std::string& empty_when = {}) {
    static constexpr const char* kAxes[] = {"x", "y", "z"};
    for (int k = 0; k < 3; ++k)
      real(stem + "_" + kAxes[k], unit, description + ", " + kAxes[k],
           [m, k, defined](const Row& r) -> std::optional<double> {
             if (defined && !defined(r)) return std::nullopt;
             return (r.*m)[k];
           },
           empty_when);
  }
  /// stem_x, stem_y, stem_z of a vector the row gives through get.
  void vec3(const std::string& stem, const std::string& unit, const std::string& description,
            std::function<Vec3(const Row&)> get) {
    static constexpr const char* kAxes[] = {"x", "y", "z"};
    for (int k = 0; k < 3; ++k)
      real(stem + "_" + kAxes[k], unit, description + ", " + kAxes[k],
           [get, k](const Row& r) -> std::optional<double> { return get(r)[k]; });
  }
  /// stem_w, stem_x, stem_y, stem_z (Hamilton, scalar first).
  void quat(const std::string& stem, const std::string& description, Quat Row::*m) {
    real(stem + "_w", "-", description + ", w", [m](const Row& r) { return (r.*m).w(); });
    real(stem + "_x", "-", description + ", x", [m](const Row& r) { return (r.*m).x(); });
    real(stem + "_y", "-", description + ", y", [m](const Row& r) { return (r.*m).y(); });
    real(stem + "_z", "-", description + ", z", [m](const Row& r) { return (r.*m).z(); });
  }
  void integer(const std::string& name, const std::string& description, CellKind kind,
               std::function<long(const Row&)> get) {
    add(name, "", description, kind).integer = std::move(get);
  }
  void text(const std::string& name, const std::string& description, std::function<std::string(const Row&)> get) {
    add(name, "", description, CellKind::Text).text = std::move(get);
  }
  std::vector<Column<Row>> take() { return std::move(cols_); }

 private:
  Column<Row>& add(std::string name, std::string unit, std::string description, CellKind kind) {
    Column<Row>& c = cols_.emplace_back();
    c.name = std::move(name);
    c.unit = std::move(unit);
    c.description = std::move(description);
    c.kind = kind;
    return c;
  }
  std::vector<Column<Row>> cols_;
};

template <class Row>
void appendCell(std::string& out, const Column<Row>& c, const Row& r) {
  switch (c.kind) {
    case CellKind::Real:
      if (const std::optional<double> v = c.real(r)) fmt::format_to(std::back_inserter(out), "{}", *v);
      break;
    case CellKind::Integer:
    case CellKind::Flag: fmt::format_to(std::back_inserter(out), "{}", c.integer(r)); break;
    case CellKind::Text: {
      std::string s = c.text(r);
      std::replace(s.begin(), s.end(), ',', ';');
      out += s;
      break;
    }
  }
}

/// The sky at a row's time, one update per row for all its columns.
struct SkyAtRow {
  sky::SkyModel model;
  double t = std::numeric_limits<double>::quiet_NaN();  // [s] of the state held
  const sky::SkyState& at(double row_t) {
    // Within the run's duration, the sky's domain, it cannot fail.
    if (row_t != t && model.update(row_t)) t = row_t;
    return model.state();
  }
};

/// r_N with an orbit; each moving constraint's axis; the Earth cones' half-angles.
void skyColumns(Table<TrajectorySample>& t, const TrajectoryLayout& layout) {
  using S = TrajectorySample;
  std::shared_ptr<SkyAtRow> sky = layout.sky ? std::make_shared<SkyAtRow>(SkyAtRow{*layout.sky}) : nullptr;
  if (sky && sky->model.orbit())
    t.vec3("r_N", "km", "the spacecraft's position, N (the GCRF)",
           [sky](const S& s) { return Vec3(sky->at(s.t).spacecraft().r_N_km); });
  for (int i = 0; i < layout.cones.size(); ++i) {
    const std::size_t ui = static_cast<std::size_t>(i);
    const BodyBinding b = layout.bodies[ui];
    const Cone c = layout.cones[i];
    const std::string& name = layout.constraints[ui];
    if (b.bound)
      t.vec3("axis_" + name, "-", fmt::format("axis of {}: the {}'s direction, N", layout.labels[ui], toString(b.body)),
             [sky, b](const S& s) { return Vec3(bodyConeMotion(b, sky->at(s.t)).axis); });
    else if (c.axis_rate != Vec3::Zero())
      t.vec3("axis_" + name, "-", fmt::format("axis of {}, turning at axis_rate, N", layout.labels[ui]),
             [c](const S& s) { return Vec3(c.kind == ConstraintKind::KeepIn ? Vec3(-c.axisAt(s.t)) : c.axisAt(s.t)); });
    if (b.bound && b.body == sky::Body::Earth)
      t.real("half_angle_" + name + "_deg", "deg",
             fmt::format("half-angle of {}: half_angle_deg plus the Earth limb's radius", layout.labels[ui]),
             [sky, b](const S& s) { return bodyConeMotion(b, sky->at(s.t)).half_angle * 180.0 / std::numbers::pi; });
  }
}

}  // namespace

TrajectoryLayout TrajectoryLayout::of(const Problem& p) {
  TrajectoryLayout l;
  for (int i = 0; i < p.cones.size(); ++i) {
    l.constraints.push_back(constraintName(p, i));
    l.labels.push_back(constraintLabel(p, i));
  }
  if (p.cones.sensorCount() > 1)
    for (int k = 0; k < p.cones.sensorCount(); ++k) l.sensors.push_back(sensorName(p, k));
  l.filter = p.safety.enabled;
  l.n_wheels = p.wheels ? p.wheels->size() : 0;
  l.estimator = p.sensing.estimated();
  l.sky = p.sky;
  l.cones = p.cones;
  l.bodies = p.cone_bodies;
  return l;
}

TrajectoryLayout TrajectoryLayout::keepOut(int n_cones, bool filter, int n_wheels) {
  TrajectoryLayout l;
  for (int i = 0; i < n_cones; ++i) {
    l.constraints.push_back(fmt::format("keep_out_{}", i + 1));
    l.labels.push_back(fmt::format("keep_out {}", i + 1));
  }
  l.filter = filter;
  l.n_wheels = n_wheels;
  return l;
}

std::vector<TrajectoryColumn> trajectoryColumns(const TrajectoryLayout& layout) {
  const int n_cones = static_cast<int>(layout.constraints.size());
  const bool filter = layout.filter;
  const int n_wheels = layout.n_wheels;
  using S = TrajectorySample;
  const auto ok = [](const S& s) { return s.status == DomainStatus::Ok; };
  const std::string not_ok = "the status is not ok (Psi and S are undefined outside the law's domain)";
  Table<S> t;
  t.number("t", "s", "time of the control instant", &S::t);
  t.quat("q", "attitude q_NB (Hamilton, scalar first), body to inertial, w >= 0", &S::q_NB);
  t.vec3("omega", "rad/s", "body rate w.r.t. inertial, body frame", &S::omega_B);
  t.number("tr_Re", "-", "tr R_e, R_e = R_ND^T R_NB (body to desired)", &S::tr_Re);
  t.number("err_angle_deg", "deg", "rotation angle of R_e", &S::err_angle_deg);
  t.real("psi", "-", "Psi of the law that ran", [ok](const S& s) { return ok(s) ? std::optional(s.psi) : std::nullopt; },
         not_ok);
  t.real("psi_x", "-", "the attractive part Psi_x",
         [ok](const S& s) { return ok(s) ? std::optional(s.psi_x) : std::nullopt; }, not_ok);
  t.vec3("ew", "rad/s", "rate error e_w = omega - R_e^T omega_d, body frame", &S::e_w);
  t.vec3("tau_nom", "N*m", "the law's torque, before the safety filter, body frame", &S::tau_nom);
  t.vec3("tau_cmd", "N*m", "commanded torque (the safety filter's output; tau_nom without it), body frame",
         &S::tau_cmd);
  t.vec3("tau", "N*m", "applied torque at t (after the actuator's limits; with wheels -G a - omega x G h), body frame",
         &S::tau);
  t.vec3("taud", "N*m", "disturbance torque at t, body frame", &S::tau_d);
  t.vec3("S", "rad/s", "sliding variable (zero for geometric-pd)", &S::S, ok, not_ok);
  t.vec3("dhat", "N*m", "the law's internal state (kulumani-lee's estimate; zero without)", &S::delta_hat);
  t.vec3("b", "-", layout.sensors.empty() ? "boresight, inertial frame"
                                            : fmt::format("boresight of sensor {}, inertial frame", layout.sensors[0]),
         &S::b_N);
  for (std::size_t k = 0; k < layout.sensors.size(); ++k)
    t.vec3(fmt::format("b_{}", layout.sensors[k]), "-",
           fmt::format("boresight of sensor {}, inertial frame", layout.sensors[k]),
           [k](const S& s) { return s.sensor_b_N[k]; });
  skyColumns(t, layout);
  t.real("margin_deg", "deg", "smallest angular margin over the constraints",
         [n_cones](const S& s) { return n_cones > 0 ? std::optional(s.min_margin_deg) : std::nullopt; },
         "the scenario has no constraints");
  for (int i = 0; i < n_cones; ++i)
    t.real(fmt::format("margin_{}_deg", layout.constraints[static_cast<std::size_t>(i)]), "deg",
           fmt::format("angular margin to {} (> 0 where it holds)", layout.labels[static_cast<std::size_t>(i)]),
           [i](const S& s) { return s.margin_deg[static_cast<std::size_t>(i)]; });
  t.integer("filter_active", "1 if the safety filter changed the torque at this step", CellKind::Flag,
            [](const S& s) { return s.filter_active ? 1L : 0L; });
  t.real("h_min", "deg", "braking barrier min_i H_i (docs/safety.md, S3): >= 0 where braking keeps every cone",
         [filter](const S& s) { return filter ? std::optional(s.h_min * 180.0 / std::numbers::pi) : std::nullopt; },
         "the safety filter is off");
  if (layout.estimator) {
    t.number("est_err_deg", "deg", "angle between the estimated and the true attitude (docs/sensing.md)",
             &S::est_err_deg);
    t.vec3("bias_est", "rad/s", "the estimator's gyro bias b_hat, body frame", &S::bias_est_B);
    t.number("est_3sigma_deg", "deg", "3 sigma of the attitude error, the largest axis of the covariance",
             &S::est_3sigma_deg);
    t.integer("tracker_valid", "1 if a star tracker measurement arrived at this step", CellKind::Flag,
              [](const S& s) { return s.tracker_valid ? 1L : 0L; });
    t.number("est_nees", "-",
             "the attitude error's normalised squared error against the covariance (chi-square, 3 dof, when "
             "consistent)",
             &S::est_nees);
  }
  for (int i = 0; i < n_wheels; ++i)
    t.real(fmt::format("wheel_speed_rpm_{}", i + 1), "rpm", fmt::format("speed of wheel {} relative to the body", i + 1),
           [i](const S& s) { return s.wheel_speed[static_cast<std::size_t>(i)] * 30.0 / std::numbers::pi; });
  for (int i = 0; i < n_wheels; ++i)
    t.real(fmt::format("wheel_torque_Nm_{}", i + 1), "N*m",
           fmt::format("net torque on wheel {} held from t: motor torque after the limits, plus friction", i + 1),
           [i](const S& s) { return s.wheel_torque[static_cast<std::size_t>(i)]; });
  if (n_wheels > 0)
    t.vec3("H_N", "N*m*s", "system angular momentum R (J omega + G h), inertial frame", &S::H_N);
  t.text("status", "the law's domain status: ok, or why the run stopped (the last row)",
         [](const S& s) { return std::string(toString(s.status)); });
  return t.take();
}

const std::vector<McColumn>& monteCarloColumns() {
  static const std::vector<McColumn> cols = [] {
    using R = McRow;
    Table<R> t;
    t.integer("run", "run index k", CellKind::Integer, [](const R& r) { return r.run; });
    t.quat("q0", "initial attitude q_NB (Hamilton, scalar first), body to inertial", &R::q0_NB);
    t.vec3("omega0", "rad/s", "initial body rate, body frame", &R::omega0_B);
    t.quat("qd", "desired attitude q_ND (Hamilton, scalar first), desired to inertial", &R::qd_ND);
    static constexpr std::array<std::array<int, 2>, 6> kInertia{{{0, 0}, {1, 1}, {2, 2}, {0, 1}, {0, 2}, {1, 2}}};
    for (const std::array<int, 2>& ij : kInertia) {
      const int i = ij[0], j = ij[1];
      t.real(fmt::format("I_{}{}", "xyz"[i], "xyz"[j]), "kg*m^2", "plant inertia, body frame",
             [i, j](const R& r) { return r.inertia_B(i, j); });
    }
    t.vec3("taud_amp", "N*m", "disturbance amplitude per axis (the constant model's vector)", &R::dist_amplitude);
    t.vec3("taud_phase", "rad", "disturbance phase per axis (sinusoid models)", &R::dist_phase);
    t.number("lambda", "1/s", "the law's lambda", &R::lambda);
    t.optional("epoch_offset_s", "s", "the run's epoch after [epoch] utc (montecarlo.epoch_spread_s)",
               &R::epoch_offset_s, "the scenario has no [epoch]");
    t.text("epoch_utc", "the run's epoch, ISO 8601 UTC to the nanosecond; empty without [epoch]",
           [](const R& r) { return r.epoch_utc; });
    t.optional("min_margin_deg", "deg", "smallest angular margin over every RK4 step", &R::min_margin_deg,
               "there are no cones, or the run could not be set up");
    t.optional("min_margin_t_s", "s", "time of the smallest margin", &R::min_margin_t_s,
               "there are no cones, or the run could not be set up");
    t.integer("violated", "1 if some margin <= 0 at some RK4 step", CellKind::Flag,
              [](const R& r) { return r.violated ? 1L : 0L; });
    t.integer("viable_start", "1 if braking can keep every cone from the start (docs/safety.md, S3)",
              CellKind::Flag, [](const R& r) { return r.viable_start ? 1L : 0L; });
    t.integer("filter_active_steps", "control steps where the safety filter changed the torque",
              CellKind::Integer, [](const R& r) { return r.filter_active_steps; });
    t.integer("filter_infeasible_steps", "control steps where no torque kept the barrier (best braking applied)",
              CellKind::Integer, [](const R& r) { return r.filter_infeasible_steps; });
    t.optional("max_wheel_speed_rpm", "rpm", "largest |wheel speed| over every RK4 step", &R::max_wheel_speed_rpm,
               "the actuator is not wheels");
    t.integer("wheel_torque_saturated_steps", "control steps where a wheel's torque or power limit bound",
              CellKind::Integer, [](const R& r) { return r.wheel_torque_saturated_steps; });
    t.integer("wheel_speed_saturated_steps", "control steps where a wheel's speed limit cut its torque",
              CellKind::Integer, [](const R& r) { return r.wheel_speed_saturated_steps; });
    t.optional("settle_time_s", "s", "first t after which the error angle stays <= settle_tol_deg", &R::settle_time_s,
               "the run did not settle");
    t.optional("reach_time_s", "s", "first t with ||S|| <= kReachTol", &R::reach_time_s,
               "||S|| never reached kReachTol (always for geometric-pd)");
    t.number("final_err_angle_deg", "deg", "error angle at the end", &R::final_err_angle_deg);
    t.number("peak_torque_Nm", "N*m", "per-axis peak of the applied torque", &R::peak_torque_Nm);
    t.number("effort_Nms", "N*m*s", "integral of ||tau applied|| dt", &R::effort_Nms);
    t.number("chattering_Nm_per_s", "N*m/s", "total variation of the applied torque per second",
             &R::chattering_Nm_per_s);
    t.optional("est_err_rms_deg", "deg", "RMS over the control instants of the estimate's attitude error",
               &R::est_err_rms_deg, "estimator.type is truth");
    t.optional("est_err_max_deg", "deg", "largest attitude error of the estimate", &R::est_err_max_deg,
               "estimator.type is truth");
    t.optional("tracker_blind_s", "s", "the star tracker's time without a measurement (the Sun)",
               &R::tracker_blind_s, "estimator.type is truth");
    t.text("status", "ok | violated | not_settled | error", [](const R& r) { return std::string(toString(r.status)); });
    t.text("detail", "the simulator's status, or the dispersion error", [](const R& r) { return r.detail; });
    return t.take();
  }();
  return cols;
}

template <class Row>
std::string csvHeader(const std::vector<Column<Row>>& cols) {
  std::string h;
  for (const Column<Row>& c : cols) {
    if (!h.empty()) h += ',';
    h += c.name;
  }
  return h;
}

template <class Row>
std::string csvText(const std::vector<Column<Row>>& cols, const std::vector<Row>& rows) {
  std::string out = csvHeader(cols);
  out += '\n';
  out.reserve(out.size() + rows.size() * cols.size() * 20);
  for (const Row& r : rows) {
    for (std::size_t i = 0; i < cols.size(); ++i) {
      if (i > 0) out += ',';
      appendCell(out, cols[i], r);
    }
    out += '\n';
  }
  return out;
}

template std::string csvHeader(const std::vector<TrajectoryColumn>&);
template std::string csvHeader(const std::vector<McColumn>&);
template std::string csvText(const std::vector<TrajectoryColumn>&, const std::vector<TrajectorySample>&);
template std::string csvText(const std::vector<McColumn>&, const std::vector<McRow>&);

}  // namespace keepout
