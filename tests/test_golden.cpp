// Golden summaries of the four demo runs (`make demo`): the real CLI,
//   keepout simulate scenarios/<name>.toml -o <tmpdir>
// run from the source root, must write a summary.json equal to
// tests/golden/<name>.summary.json within the tolerances below. A failure
// names every differing key path with both values and the tolerance.
// After an intended change of results, refresh with `make golden` and review
// `git diff tests/golden` before committing.

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

namespace {

using Json = nlohmann::json;
namespace fs = std::filesystem;

// --- tolerances ------------------------------------------------------------------
// Strings, booleans, nulls, integers (steps, counts, cone index) and array
// lengths compare exactly: they are discrete outcomes, and any change is a
// change of behaviour.
//
// Floating-point numbers: |got - golden| <= kRelTol |golden| + kAbsTol.
// A run is bitwise reproducible on one build, but another compiler, -O level,
// FMA contraction or libm changes the last bits of sin/cos/sqrt; the closed
// loop contracts, so such rounding stays far below 1e-9 relative over the
// 20000 steps, while any real change of the numerics (a gain, a step, a
// formula, a default) moves the summary by >= 1e-6 relative.
constexpr double kRelTol = 1e-9;
// Absolute floor for values at or near zero (zero vector components, final
// potentials ~1e-10), where a relative tolerance alone would demand an exact
// zero or ~1e-19: 1e-12 is below any meaningful magnitude in summary.json.
constexpr double kAbsTol = 1e-12;
// Top-level keys not compared: wall_time_s is the measured run time.
const std::vector<std::string> kIgnoredKeys = {"wall_time_s"};

const char* const kRefreshHint =
    "If this change of results is intended, refresh the golden files with `make golden` "
    "and review `git diff tests/golden` before committing.";

std::string num(const Json& v) {
  if (!v.is_number_float()) return v.dump();
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.17g", v.get<double>());
  return buf;
}

std::string kind(const Json& v) {
  if (v.is_number_integer()) return "integer";  // signed and unsigned alike
  if (v.is_number_float()) return "float";
  return v.type_name();
}

/// Every difference between a golden document and a new one, one message per
/// key path ("cones[0].axis[1]"), each with both values and the tolerance.
void diffJson(const Json& golden, const Json& got, const std::string& path, std::vector<std::string>& out) {
  const std::string where = path.empty() ? "(document)" : path;
  if (kind(golden) != kind(got)) {
    out.push_back(where + ": type differs: golden " + kind(golden) + " " + golden.dump() + ", got " + kind(got) + " " +
                  got.dump() + " (types must match exactly)");
    return;
  }
  if (golden.is_object()) {
    for (auto it = golden.begin(); it != golden.end(); ++it) {
      const std::string p = path.empty() ? it.key() : path + "." + it.key();
      if (path.empty() && std::count(kIgnoredKeys.begin(), kIgnoredKeys.end(), it.key())) continue;
      if (!got.contains(it.key()))
        out.push_back(p + ": missing in the new summary (golden " + it.value().dump() + ")");
      else
        diffJson(it.value(), got.at(it.key()), p, out);
    }
    for (auto it = got.begin(); it != got.end(); ++it) {
      if (path.empty() && std::count(kIgnoredKeys.begin(), kIgnoredKeys.end(), it.key())) continue;
      if (!golden.contains(it.key()))
        out.push_back((path.empty() ? it.key() : path + "." + it.key()) + ": missing in the golden file (got " +
                      it.value().dump() + ")");
    }
  } else if (golden.is_array()) {
    if (golden.size() != got.size()) {
      out.push_back(where + ": array length differs: golden " + std::to_string(golden.size()) + ", got " +
                    std::to_string(got.size()) + " (lengths must match exactly)");
      return;
    }
    for (std::size_t i = 0; i < golden.size(); ++i)
      diffJson(golden[i], got[i], path + "[" + std::to_string(i) + "]", out);
  } else if (golden.is_number_float()) {
    const double a = golden.get<double>(), b = got.get<double>();
    const double tol = kRelTol * std::abs(a) + kAbsTol;
    if (!(std::abs(b - a) <= tol)) {
      char buf[160];
      std::snprintf(buf, sizeof buf, " (|diff| %.3g > tol %.3g = %g relative + %g absolute)", std::fabs(b - a), tol,
                    kRelTol, kAbsTol);
      out.push_back(where + ": golden " + num(golden) + ", got " + num(got) + buf);
    }
  } else if (golden != got) {  // string, boolean, null, integer: exact
    out.push_back(where + ": golden " + golden.dump() + ", got " + got.dump() + " (must match exactly)");
  }
}

std::vector<std::string> diffJson(const Json& golden, const Json& got) {
  std::vector<std::string> out;
  diffJson(golden, got, "", out);
  return out;
}

std::string joined(const std::vector<std::string>& lines) {
  std::string s;
  for (const std::string& l : lines) s += "  " + l + "\n";
  return s;
}

Json readJson(const fs::path& p) {
  std::ifstream f(p);
  if (!f) throw std::runtime_error("cannot read " + p.string());
  return Json::parse(f);
}

std::string slurp(const fs::path& p) {
  std::ifstream f(p);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

fs::path goldenPath(const std::string& name) {
  return fs::path(KEEPOUT_SOURCE_DIR) / "tests" / "golden" / (name + ".summary.json");
}

const std::vector<std::string> kDemoScenarios = {"example1", "example1_unconstrained", "example2",
                                                 "example2_unconstrained"};

}  // namespace

class GoldenSummary : public ::testing::TestWithParam<std::string> {};

TEST_P(GoldenSummary, MatchesTheCheckedInFile) {
  const std::string name = GetParam();
  const fs::path golden_file = goldenPath(name);
  ASSERT_TRUE(fs::exists(golden_file)) << golden_file.string() << " is missing: create it with `make golden`.";
  const fs::path dir = fs::temp_directory_path() / ("keepout_golden_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  const fs::path out = dir / "run", log = dir / "cli.log";
  // the same command as `make golden`, from the source root
  const std::string cmd = "cd '" + std::string(KEEPOUT_SOURCE_DIR) + "' && '" + std::string(KEEPOUT_CLI) +
                          "' simulate scenarios/" + name + ".toml -o '" + out.string() + "' > '" + log.string() +
                          "' 2>&1";
  const int rc = std::system(cmd.c_str());
  ASSERT_TRUE(WIFEXITED(rc) && WEXITSTATUS(rc) == 0) << cmd << "\nexit status " << rc << ", output:\n" << slurp(log);
  const Json got = readJson(out / "summary.json"), golden = readJson(golden_file);
  const std::vector<std::string> diffs = diffJson(golden, got);
  EXPECT_TRUE(diffs.empty()) << name << ": " << diffs.size() << " difference(s) between " << golden_file.string()
                             << " and the new " << (out / "summary.json").string() << ":\n"
                             << joined(diffs) << kRefreshHint;
  std::printf("[ golden   ] %-24s %zu top-level keys, %zu differences\n", name.c_str(), golden.size(), diffs.size());
  if (diffs.empty()) fs::remove_all(dir);  // kept on failure for inspection
}

INSTANTIATE_TEST_SUITE_P(Demo, GoldenSummary, ::testing::ValuesIn(kDemoScenarios),
                         [](const ::testing::TestParamInfo<std::string>& i) { return i.param; });

// The comparison must not pass vacuously: a perturbed copy of a golden
// document is reported, key by key; a copy within tolerance is not.
TEST(GoldenCompare, ReportsAPerturbedNumberAndARemovedKey) {
  const Json golden = readJson(goldenPath("example1"));
  ASSERT_TRUE(golden.at("min_margin_deg").is_number_float());
  ASSERT_TRUE(golden.contains("settle_time_s"));
  EXPECT_TRUE(diffJson(golden, golden).empty());

  Json bad = golden;
  bad["min_margin_deg"] = golden.at("min_margin_deg").get<double>() * (1.0 + 1e-6);  // 1e-6 relative
  bad.erase("settle_time_s");
  const std::vector<std::string> d = diffJson(golden, bad);
  ASSERT_EQ(d.size(), 2u) << joined(d);
  EXPECT_EQ(d[0].rfind("min_margin_deg: golden ", 0), 0u) << d[0];  // object keys iterate sorted
  EXPECT_NE(d[0].find("tol"), std::string::npos) << d[0];
  EXPECT_EQ(d[1].rfind("settle_time_s: missing in the new summary", 0), 0u) << d[1];
  std::printf("[ golden   ] a perturbed copy is reported as:\n%s", joined(d).c_str());

  // within tolerance (1e-11 relative) and the ignored wall time: no difference
  Json close = golden;
  close["min_margin_deg"] = golden.at("min_margin_deg").get<double>() * (1.0 + 1e-11);
  close["wall_time_s"] = 123.0;
  close["final_delta_hat"][0] = 1e-13;  // golden 0.0: inside the absolute floor
  EXPECT_TRUE(diffJson(golden, close).empty()) << joined(diffJson(golden, close));

  // every other kind of difference, each named by its full key path
  Json other = golden;
  other["steps"] = golden.at("steps").get<long>() + 1;                                      // integer
  other["violated"] = !golden.at("violated").get<bool>();                                   // boolean
  other["law"] = "x";                                                                       // string
  other["cones"][0]["axis"][1] = golden["cones"][0]["axis"][1].get<double>() * (1 + 2e-9);  // nested float
  other["boresight"].push_back(0.0);                                                        // array length
  other["terminated_t_s"] = 1.0;                                                            // null -> float
  other["new_key"] = 1;                                                                     // absent from golden
  const std::string all = joined(diffJson(golden, other));
  EXPECT_EQ(diffJson(golden, other).size(), 7u) << all;
  for (const char* p : {"steps:", "violated:", "law:", "cones[0].axis[1]:", "boresight: array length",
                        "terminated_t_s: type differs", "new_key: missing in the golden file"})
    EXPECT_NE(all.find(p), std::string::npos) << p << " not in\n" << all;
}
