#include "keepout/io/export.hpp"

#include <fmt/format.h>

#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>

#include "csv.hpp"
#include "keepout/io/loader.hpp"
#include "keepout/tolerances.hpp"

namespace keepout {

namespace {

// Days from 1970-01-01 to the proleptic Gregorian date y-m-d (the civil
// calendar; exact for every year of interest).
long long daysFromCivil(long long y, unsigned m, unsigned d) {
  y -= m <= 2;
  const long long era = (y >= 0 ? y : y - 399) / 400;
  const unsigned yoe = static_cast<unsigned>(y - era * 400);                  // [0, 399]
  const unsigned doy = (153 * (m + (m > 2 ? -3 : 9)) + 2) / 5 + d - 1;        // [0, 365]
  const unsigned doe = yoe * 365 + yoe / 4 - yoe / 100 + doy;                 // [0, 146096]
  return era * 146097 + static_cast<long long>(doe) - 719468;
}

void civilFromDays(long long z, long long& y, unsigned& m, unsigned& d) {
  z += 719468;
  const long long era = (z >= 0 ? z : z - 146096) / 146097;
  const unsigned doe = static_cast<unsigned>(z - era * 146097);
  const unsigned yoe = (doe - doe / 1460 + doe / 36524 - doe / 146096) / 365;
  y = static_cast<long long>(yoe) + era * 400;
  const unsigned doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
  const unsigned mp = (5 * doy + 2) / 153;
  d = doy - (153 * mp + 2) / 5 + 1;
  m = mp < 10 ? mp + 3 : mp - 9;
  y += m <= 2;
}

bool leapYear(long long y) { return (y % 4 == 0 && y % 100 != 0) || y % 400 == 0; }

}  // namespace

UtcEpoch UtcEpoch::parse(const std::string& text) {
  const auto bad = [&]() -> UtcEpoch {
    throw std::invalid_argument("epoch '" + text + "': expected YYYY-MM-DDThh:mm:ss[.ffffff] (UTC)");
  };
  int y = 0, mo = 0, d = 0, h = 0, mi = 0, consumed = 0;
  double s = 0.0;
  if (std::sscanf(text.c_str(), "%4d-%2d-%2dT%2d:%2d:%lf%n", &y, &mo, &d, &h, &mi, &s, &consumed) != 6 ||
      consumed != static_cast<int>(text.size()) || text.size() < 19 || text[4] != '-' || text[7] != '-' ||
      text[10] != 'T' || text[13] != ':' || text[16] != ':')
    return bad();
  static constexpr int kMonthDays[] = {31, 28, 31, 30, 31, 30, 31, 31, 30, 31, 30, 31};
  if (mo < 1 || mo > 12) return bad();
  const int month_days = kMonthDays[mo - 1] + (mo == 2 && leapYear(y) ? 1 : 0);
  if (d < 1 || d > month_days || h > 23 || mi > 59 || !(s >= 0.0 && s < 60.0)) return bad();
  UtcEpoch e;
  e.days = daysFromCivil(y, static_cast<unsigned>(mo), static_cast<unsigned>(d));
  e.seconds = h * 3600.0 + mi * 60.0 + s;
  return e;
}

std::string UtcEpoch::plus(double dt) const {
  // Whole microseconds, so that the carry into minutes and days is exact.
  const long long us_day = 86'400'000'000LL;
  long long us = std::llround((seconds + dt) * 1e6);
  long long day = days + (us >= 0 ? us / us_day : -((-us + us_day - 1) / us_day));
  us -= (day - days) * us_day;
  long long y = 0;
  unsigned m = 0, d = 0;
  civilFromDays(day, y, m, d);
  const long long hh = us / 3'600'000'000LL, mm = us / 60'000'000LL % 60, ss = us / 1'000'000 % 60, frac = us % 1'000'000;
  return fmt::format("{:04d}-{:02d}-{:02d}T{:02d}:{:02d}:{:02d}.{:06d}", y, m, d, hh, mm, ss, frac);
}

AttitudeHistory readAttitudeHistory(const std::string& dir) {
  AttitudeHistory h;
  const std::string summary = dir + "/summary.json", csv = dir + "/trajectory.csv";
  {
    std::ifstream f(summary);
    if (!f) throw ScenarioError(summary + ": cannot open file (a run directory written by `keepout simulate`)");
    try {
      h.scenario = nlohmann::json::parse(f).at("scenario").get<std::string>();
    } catch (const nlohmann::json::exception& e) {
      throw ScenarioError(fmt::format("{}: not a run summary ({})", summary, e.what()));
    }
  }
  std::ifstream f(csv);
  if (!f) throw ScenarioError(csv + ": cannot open file (a run directory written by `keepout simulate`)");
  std::string line;
  if (!std::getline(f, line)) throw ScenarioError(csv + ": empty file (no header)");
  const std::string header_line = line;  // the header's cells view it while `line` reads the rows
  const std::vector<std::string_view> header = detail::splitCsvLine(header_line);
  const auto column = [&](const char* name) {
    for (std::size_t i = 0; i < header.size(); ++i)
      if (header[i] == name) return i;
    throw ScenarioError(fmt::format("{}: line 1: missing column '{}'", csv, name));
  };
  const std::size_t it = column("t"), iw = column("q_w"), ix = column("q_x"), iy = column("q_y"), iz = column("q_z"),
                    ox = column("omega_x"), oy = column("omega_y"), oz = column("omega_z");
  long n = 1;
  while (std::getline(f, line)) {
    ++n;
    if (line.empty()) continue;
    const std::vector<std::string_view> cells = detail::splitCsvLine(line);
    const auto number = [&](std::size_t i) {
      if (i >= cells.size()) throw ScenarioError(fmt::format("{}: line {}: missing column '{}'", csv, n, header[i]));
      const std::optional<double> v = detail::csvNumber(cells[i]);
      if (!v)
        throw ScenarioError(fmt::format("{}: line {}, column '{}' = '{}': not a finite number", csv, n, header[i],
                                        cells[i]));
      return *v;
    };
    const double t = number(it);
    if (!h.t_s.empty() && !(t > h.t_s.back()))
      throw ScenarioError(fmt::format("{}: line {}, column 't' = {}: times must increase", csv, n, t));
    const Quat q(number(iw), number(ix), number(iy), number(iz));
    if (std::abs(q.norm() - 1.0) > tol::kUnitNorm)
      throw ScenarioError(fmt::format("{}: line {}: quaternion norm {:.12g} is not 1", csv, n, q.norm()));
    h.t_s.push_back(t);
    h.q_NB.push_back(q);
    h.omega_BN_B.emplace_back(number(ox), number(oy), number(oz));
  }
  if (h.t_s.empty()) throw ScenarioError(csv + ": no data rows");
  return h;
}

std::string aemText(const AttitudeHistory& h, const AemOptions& o) {
  std::string out;
  const auto kv = [&](const char* key, const std::string& value) { out += fmt::format("{:<16}= {}\n", key, value); };
  kv("CCSDS_AEM_VERS", "1.0");
  kv("CREATION_DATE", o.creation_date);
  kv("ORIGINATOR", "keepout");
  out += "\nMETA_START\n";
  out += fmt::format("COMMENT keepout run of scenario: {}\n", h.scenario);
  out += "COMMENT quaternion = q_NB (Hamilton), the rotation from REF_FRAME_A (inertial N) to REF_FRAME_B (body B)\n";
  kv("OBJECT_NAME", o.object_name);
  kv("OBJECT_ID", o.object_id);
  kv("CENTER_NAME", o.center_name);
  kv("REF_FRAME_A", o.ref_frame_a);
  kv("REF_FRAME_B", o.ref_frame_b);
  kv("ATTITUDE_DIR", "A2B");
  kv("TIME_SYSTEM", "UTC");
  kv("START_TIME", o.epoch.plus(h.t_s.front()));
  kv("STOP_TIME", o.epoch.plus(h.t_s.back()));
  kv("ATTITUDE_TYPE", "QUATERNION");
  kv("QUATERNION_TYPE", "LAST");
  out += "META_STOP\n\nDATA_START\n";
  for (std::size_t k = 0; k < h.t_s.size(); ++k) {
    const Quat& q = h.q_NB[k];
    out += fmt::format("{} {:.17g} {:.17g} {:.17g} {:.17g}\n", o.epoch.plus(h.t_s[k]), q.x(), q.y(), q.z(), q.w());
  }
  out += "DATA_STOP\n";
  return out;
}

std::string mrpCsvText(const AttitudeHistory& h) {
  std::string out = "t_s,sigma_BN_1,sigma_BN_2,sigma_BN_3,omega_BN_B_1,omega_BN_B_2,omega_BN_B_3\n";
  for (std::size_t k = 0; k < h.t_s.size(); ++k) {
    const Quat& q = h.q_NB[k];
    const double s = q.w() >= 0.0 ? 1.0 : -1.0;  // the short set: w >= 0 gives |sigma| <= 1
    const Vec3 sigma = s * q.vec() / (1.0 + s * q.w());
    const Vec3& w = h.omega_BN_B[k];
    out += fmt::format("{},{},{},{},{},{},{}\n", h.t_s[k], sigma.x(), sigma.y(), sigma.z(), w.x(), w.y(), w.z());
  }
  return out;
}

}  // namespace keepout
