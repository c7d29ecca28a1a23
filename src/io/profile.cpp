#include "keepout/io/profile.hpp"

#include <numbers>
#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <optional>

#include "csv.hpp"
#include "read_text.hpp"
#include "keepout/io/loader.hpp"
#include "keepout/limits.hpp"
#include "keepout/simulation/reference.hpp"
#include "keepout/tolerances.hpp"

namespace keepout {

namespace {

// The columns, in the order of their slots below.
constexpr std::array<std::string_view, 8> kColumns = {"t", "q_w", "q_x", "q_y", "q_z", "omega_x", "omega_y", "omega_z"};
constexpr std::string_view kAllowed = "t, q_w, q_x, q_y, q_z, and optionally omega_x, omega_y, omega_z";

// Column slot -> the cell index in a row, from the header.
struct Header {
  std::array<std::optional<std::size_t>, 8> cell;
  std::size_t cells = 0;
  bool omega = false;
};

struct Reader {
  std::string_view label;

  [[noreturn]] void fail(long line, std::string_view what) const {
    throw ScenarioError(fmt::format("{}: line {}: {}", label, line, what));
  }

  Header header(std::string_view text, long line) const {
    Header h;
    const std::vector<std::string_view> names = detail::splitCsvLine(text);
    h.cells = names.size();
    for (std::size_t i = 0; i < names.size(); ++i) {
      std::size_t slot = 0;
      while (slot < kColumns.size() && kColumns[slot] != names[i]) ++slot;
      if (slot == kColumns.size())
        fail(line, fmt::format("unknown column '{}' in the header, the first line that is not blank or a # "
                               "comment (allowed: {})",
                               names[i], kAllowed));
      if (h.cell[slot]) fail(line, fmt::format("column '{}' appears twice in the header", names[i]));
      h.cell[slot] = i;
    }
    for (std::size_t slot = 0; slot < 5; ++slot)
      if (!h.cell[slot])
        fail(line, fmt::format("missing column '{}' in the header (a profile has {})", kColumns[slot], kAllowed));
    const int omegas = h.cell[5].has_value() + h.cell[6].has_value() + h.cell[7].has_value();
    if (omegas != 0 && omegas != 3)
      fail(line, fmt::format("the header has {} of omega_x, omega_y, omega_z: give all three or none", omegas));
    h.omega = omegas == 3;
    return h;
  }

  /// The row's values by slot.
  std::array<double, 8> row(const Header& h, std::string_view text, long line) const {
    const std::vector<std::string_view> cells = detail::splitCsvLine(text);
    if (cells.size() != h.cells) {
      std::string missing;
      for (std::size_t slot = 0; slot < kColumns.size(); ++slot)
        if (h.cell[slot] && *h.cell[slot] >= cells.size()) {
          missing = fmt::format(": column '{}' is missing", kColumns[slot]);
          break;
        }
      fail(line, fmt::format("{} cells where the header has {}{}", cells.size(), h.cells, missing));
    }
    std::array<double, 8> v{};
    for (std::size_t slot = 0; slot < kColumns.size(); ++slot) {
      if (!h.cell[slot]) continue;
      const std::string_view cell = cells[*h.cell[slot]];
      const std::optional<double> x = detail::csvNumber(cell);
      if (!x) fail(line, fmt::format("column {} = '{}': not a finite number", kColumns[slot], cell));
      v[slot] = *x;
    }
    return v;
  }
};

/// Given rates must agree with the rates the attitudes imply (their
/// second-order estimate) to tol::kProfileRateMismatch of the profile's peak
/// rate: the interpolant honours both, and rates in the wrong frame or in
/// deg/s would make it loop between rows.
void checkRates(const ReferenceProfile& p, const Reader& rd) {
  if (p.omega_D.empty()) return;
  const std::vector<Vec3> implied = ReferenceTrajectory::knotRates(p.t_s, p.R_ND, {}).omega_D;
  double peak = tol::kProfileRateFloor;  // [rad/s]
  for (std::size_t i = 0; i < implied.size(); ++i) peak = std::max({peak, implied[i].norm(), p.omega_D[i].norm()});
  for (std::size_t i = 0; i < implied.size(); ++i) {
    const double off = (implied[i] - p.omega_D[i]).norm() / peak;
    if (off <= tol::kProfileRateMismatch) continue;
    const Vec3 &g = p.omega_D[i], &w = implied[i];
    rd.fail(p.line[i], fmt::format("columns omega_x, omega_y, omega_z = [{:.6g}, {:.6g}, {:.6g}] differ from the rate "
                                   "the attitudes imply, [{:.6g}, {:.6g}, {:.6g}] rad/s, by {:.3g} % of the profile's "
                                   "peak rate {:.6g} rad/s (at most {:g} %): omega is omega_DN_D, in the desired "
                                   "frame, in rad/s",
                                   g.x(), g.y(), g.z(), w.x(), w.y(), w.z(), 100.0 * off, peak,
                                   100.0 * tol::kProfileRateMismatch));
  }
}

}  // namespace

ReferenceProfile parseProfile(std::string_view text, const std::string& label) {
  const Reader rd{label};
  if (text.substr(0, 3) == "\xEF\xBB\xBF") text.remove_prefix(3);  // a UTF-8 byte-order mark
  ReferenceProfile p;
  std::optional<Header> header;
  long line = 0;
  while (!text.empty()) {
    const std::size_t nl = text.find('\n');
    const std::string_view raw = text.substr(0, nl);
    text.remove_prefix(nl == std::string_view::npos ? text.size() : nl + 1);
    ++line;
    const std::size_t first = raw.find_first_not_of(" \t\r");
    if (first == std::string_view::npos || raw[first] == '#') continue;
    if (!header) {
      header = rd.header(raw, line);
      continue;
    }
    if (p.t_s.size() == limits::kMaxProfileRows)
      rd.fail(line, fmt::format("more than {} rows (docs/scenario.md, \"Limits\"): resample the profile",
                                limits::kMaxProfileRows));
    const std::array<double, 8> v = rd.row(*header, raw, line);
    const double t = v[0];  // [s]
    if (p.t_s.empty() && t != 0.0)
      rd.fail(line, fmt::format("column t = {}: the first row must be at t = 0 s, the scenario's start "
                                "(shift the times)",
                                t));
    if (!p.t_s.empty() && !(t > p.t_s.back()))
      rd.fail(line, fmt::format("column t = {}: times must increase strictly (line {} has t = {})", t,
                                p.line.back(), p.t_s.back()));
    if (!p.t_s.empty() && !(t - p.t_s.back() >= limits::kMinProfileRowSpacing))
      rd.fail(line, fmt::format("column t = {}: {:.3g} s after line {}; rows must be at least {:g} s apart "
                                "(docs/scenario.md, \"Limits\")",
                                t, t - p.t_s.back(), p.line.back(), limits::kMinProfileRowSpacing));
    if (t > limits::kMaxProfileTime)
      rd.fail(line, fmt::format("column t = {}: a profile spans at most {:g} s (docs/scenario.md, \"Limits\"): "
                                "are the times seconds from the start?",
                                t, limits::kMaxProfileTime));
    const Eigen::Vector4d q(v[1], v[2], v[3], v[4]);  // w, x, y, z
    const double n = q.norm();
    if (!(std::abs(n - 1.0) <= tol::kRotationInput))
      rd.fail(line, fmt::format("columns q_w, q_x, q_y, q_z = [{}, {}, {}, {}]: the quaternion's norm is {:.9g}, "
                                "not 1 (to {:g})",
                                v[1], v[2], v[3], v[4], n, tol::kRotationInput));
    const Mat3 R = so3::fromQuaternion(Quat(q[0], q[1], q[2], q[3]));
    if (!p.R_ND.empty()) {
      const double turn = so3::angle(p.R_ND.back().transpose() * R);  // [rad]
      if (turn > limits::kMaxProfileRowTurn)
        rd.fail(line, fmt::format("the attitude turns {:.6g} deg from the row of line {}; at most {:g} deg is "
                                  "allowed between rows (docs/scenario.md, \"Limits\"): sample the profile "
                                  "more finely",
                                  turn * 180.0 / std::numbers::pi, p.line.back(), limits::kMaxProfileRowTurn * 180.0 / std::numbers::pi));
    }
    p.t_s.push_back(t);
    p.R_ND.push_back(R);
    if (header->omega) p.omega_D.emplace_back(v[5], v[6], v[7]);
    p.line.push_back(line);
  }
  if (!header) throw ScenarioError(fmt::format("{}: no header line (a profile has columns {})", label, kAllowed));
  if (p.t_s.size() < 2)
    throw ScenarioError(fmt::format("{}: {} data row{}: a profile needs at least two", label, p.t_s.size(),
                                    p.t_s.size() == 1 ? "" : "s"));
  checkRates(p, rd);
  return p;
}

ReferenceProfile readProfile(const std::string& path) {
  return parseProfile(detail::readText(path, limits::kMaxProfileBytes, ""), path);
}

}  // namespace keepout
