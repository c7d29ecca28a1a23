#pragma once
// Private to src/io: reading one TOML table of a scenario through the schema
// (io/schema.hpp). Every typed read takes its default and its range from the
// key's schema entry, fails with the entry's one-line text, and records the
// resolved value for the settings echo (Scenario::settings).

#include <numbers>
#include <fmt/format.h>

#include <cmath>
#include <optional>
#include <string>
#include <string_view>
#include <toml++/toml.h>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "keepout/io/loader.hpp"
#include "keepout/io/schema.hpp"

namespace keepout::detail {

inline constexpr double kRadPerDeg = std::numbers::pi / 180.0;

/// "a.b" from "a" and "b"; key alone when prefix is empty.
std::string join(std::string_view prefix, std::string_view key);
/// The segments of a dotted path.
std::vector<std::string> splitPath(std::string_view path);
/// A segment that is an array index ("0", "12").
bool isIndex(std::string_view seg);

/// A value as it appears in messages: numbers to 6 significant digits,
/// arrays [a, b], tables {k = v}.
std::string render(const toml::node& n);

std::optional<double> asDouble(const toml::node& n);

/// N finite numbers from a TOML array of length N; nullopt on any mismatch.
template <int N>
std::optional<Eigen::Matrix<double, N, 1>> asVector(const toml::node& n) {
  const toml::array* a = n.as_array();
  if (!a || a->size() != static_cast<std::size_t>(N)) return std::nullopt;
  Eigen::Matrix<double, N, 1> v;
  for (int i = 0; i < N; ++i) {
    const auto x = asDouble(*a->get(static_cast<std::size_t>(i)));
    if (!x || !std::isfinite(*x)) return std::nullopt;
    v[i] = *x;
  }
  return v;
}

/// Where messages come from: the file path as given, or "--set key=value".
struct Source {
  std::string label;

  [[noreturn]] void fail(std::string_view key, std::string_view value, std::string_view what) const {
    throw ScenarioError(fmt::format("{}: {} = {}: {}", label, key, value, what));
  }
  [[noreturn]] void failLine(std::string_view what) const { throw ScenarioError(fmt::format("{}: {}", label, what)); }
};

/// The values read through the schema, by their dotted path in the file.
class Settings {
 public:
  void record(std::string path, nlohmann::ordered_json value) { values_.emplace_back(std::move(path), std::move(value)); }
  /// The values nested as in the file (tables as objects, arrays of tables
  /// as arrays), in the schema's order.
  nlohmann::ordered_json nested() const;

 private:
  std::vector<std::pair<std::string, nlohmann::ordered_json>> values_;
};

/// One TOML table of the scenario (possibly absent): its dotted path in the
/// file and its schema pattern ('#' for indices).
class Section {
 public:
  Section(const Source& src, Settings& settings, const toml::table* t, std::string path, std::string pattern)
      : src_(src), settings_(settings), t_(t), path_(std::move(path)), pattern_(std::move(pattern)) {}

  bool present() const { return t_ != nullptr; }
  const toml::node* get(std::string_view k) const { return t_ ? t_->get(k) : nullptr; }
  bool has(std::string_view k) const { return get(k) != nullptr; }
  std::string key(std::string_view k) const { return join(path_, k); }
  std::string shown(std::string_view k) const { return has(k) ? render(*get(k)) : "<missing>"; }
  /// The schema entry of key k of this table; std::logic_error if it has none.
  const SchemaKey& entry(std::string_view k) const;

  [[noreturn]] void fail(std::string_view k, std::string_view what) const { src_.fail(key(k), shown(k), what); }
  /// For a check on a value that may have come from a default: shows
  /// default_text when the key is absent.
  [[noreturn]] void failAs(std::string_view k, std::string_view default_text, std::string_view what) const {
    src_.fail(key(k), has(k) ? shown(k) : fmt::format("{} (default)", default_text), what);
  }

  Section sub(std::string_view k) const;
  /// The i-th table of the array of tables at key k.
  Section subAt(std::string_view k, std::size_t i) const;
  /// The number of tables of the array of tables at k (0 when absent and
  /// optional), checked against the entry's range.
  std::size_t tableCount(std::string_view k) const;
  /// Rejects every key of this table whose entry is not used with `model = model`.
  void rejectUnused(std::string_view model) const;

  // Typed reads: the file value, else the entry's default (`computed` for
  // a Computed default); a missing Required key, a wrong type or a value
  // outside the entry's range or choices fails. Each records what it returns.
  double number(std::string_view k, std::optional<double> computed = std::nullopt) const;
  int integer(std::string_view k) const;
  /// An IntegerList; empty when absent.
  std::vector<int> integers(std::string_view k) const;
  bool boolean(std::string_view k) const;
  std::string choice(std::string_view k) const;
  std::string string(std::string_view k, const std::string& computed) const;
  /// nullopt for "auto".
  std::optional<double> numberOrAuto(std::string_view k) const;
  Vec3 vec3(std::string_view k, std::optional<Vec3> computed = std::nullopt) const;
  Eigen::Vector4d quaternion(std::string_view k) const;
  Mat3 mat3(std::string_view k) const;

  /// Records a value read without a typed read (e.g. a default attitude).
  void record(std::string_view k, nlohmann::ordered_json value) const { settings_.record(key(k), std::move(value)); }

 private:
  /// The node of k; nullptr when absent and not Required (a Required key fails).
  const toml::node* given(std::string_view k, const SchemaKey& e) const;
  template <int N>
  Eigen::Matrix<double, N, 1> vector(std::string_view k, const SchemaKey& e,
                                     std::optional<Eigen::Matrix<double, N, 1>> fallback) const;

  const Source& src_;
  Settings& settings_;
  const toml::table* t_;
  std::string path_;
  std::string pattern_;
};

}  // namespace keepout::detail
