// Reading one TOML table through the schema (toml_section.hpp).

#include "toml_section.hpp"

#include <fmt/ranges.h>

#include <algorithm>
#include <charconv>
#include <climits>
#include <cmath>
#include <sstream>
#include <stdexcept>

namespace keepout::detail {

std::string join(std::string_view prefix, std::string_view key) {
  return prefix.empty() ? std::string(key) : fmt::format("{}.{}", prefix, key);
}

std::vector<std::string> splitPath(std::string_view path) {
  std::vector<std::string> segs;
  std::size_t from = 0;
  for (std::size_t dot = path.find('.'); dot != std::string_view::npos; dot = path.find('.', from)) {
    segs.emplace_back(path.substr(from, dot - from));
    from = dot + 1;
  }
  segs.emplace_back(path.substr(from));
  return segs;
}

bool isIndex(std::string_view seg) {
  return !seg.empty() && std::all_of(seg.begin(), seg.end(), [](char ch) { return ch >= '0' && ch <= '9'; });
}

std::string render(const toml::node& n) {
  if (const auto* v = n.as_integer()) return fmt::format("{}", v->get());
  if (const auto* v = n.as_floating_point()) return fmt::format("{:.6g}", v->get());
  if (const auto* v = n.as_boolean()) return v->get() ? "true" : "false";
  if (const auto* v = n.as_string()) return fmt::format("\"{}\"", v->get());
  if (const auto* a = n.as_array()) {
    std::string s = "[";
    for (std::size_t i = 0; i < a->size(); ++i) s += (i ? ", " : "") + render(*a->get(i));
    return s + "]";
  }
  if (const auto* t = n.as_table()) {
    std::string s = "{";
    for (auto&& [k, v] : *t) s += fmt::format("{}{} = {}", s.size() > 1 ? ", " : "", k.str(), render(v));
    return s + "}";
  }
  std::ostringstream os;  // dates and times: TOML's own spelling
  n.visit([&os](const auto& x) { os << x; });
  return os.str();
}

std::optional<double> asDouble(const toml::node& n) {
  if (const auto* i = n.as_integer()) return static_cast<double>(i->get());
  if (const auto* f = n.as_floating_point()) return f->get();
  return std::nullopt;
}

// ---- settings ----------------------------------------------------------------

namespace {

/// The schema pattern of a file path: indices become '#'.
std::string patternOf(std::string_view path) {
  std::string p;
  for (const std::string& seg : splitPath(path)) p = join(p, isIndex(seg) ? "#" : seg);
  return p;
}

void insertAt(nlohmann::ordered_json& root, std::string_view path, const nlohmann::ordered_json& value) {
  nlohmann::ordered_json* at = &root;
  for (const std::string& seg : splitPath(path)) {
    if (isIndex(seg)) {
      std::size_t i = 0;
      std::from_chars(seg.data(), seg.data() + seg.size(), i);
      if (!at->is_array()) *at = nlohmann::ordered_json::array();
      while (at->size() <= i) at->push_back(nlohmann::ordered_json::object());
      at = &(*at)[i];
    } else {
      if (!at->is_object()) *at = nlohmann::ordered_json::object();
      at = &(*at)[seg];
    }
  }
  *at = value;
}

nlohmann::ordered_json vectorJson(const auto& v) {
  nlohmann::ordered_json a = nlohmann::ordered_json::array();
  for (Eigen::Index i = 0; i < v.size(); ++i) a.push_back(v[i]);
  return a;
}

}  // namespace

nlohmann::ordered_json Settings::nested() const {
  nlohmann::ordered_json out = nlohmann::ordered_json::object();
  for (const std::string& leaf : schemaLeaves())
    for (const auto& [path, value] : values_)
      if (patternOf(path) == leaf) insertAt(out, path, value);
  return out;
}

// ---- tables ------------------------------------------------------------------

const SchemaKey& Section::entry(std::string_view k) const {
  const std::string p = join(pattern_, k);
  const SchemaKey* e = findSchemaKey(p);
  if (!e) throw std::logic_error(fmt::format("scenario loader: '{}' is not in the schema (io/schema.hpp)", p));
  return *e;
}

Section Section::sub(std::string_view k) const {
  const toml::node* n = get(k);
  if (n && !n->is_table()) fail(k, "must be a table");
  return Section(src_, settings_, n ? n->as_table() : nullptr, key(k), join(pattern_, k));
}

Section Section::subAt(std::string_view k, std::size_t i) const {
  return Section(src_, settings_, get(k)->as_array()->get(i)->as_table(), fmt::format("{}.{}", key(k), i),
                 join(pattern_, k) + ".#");
}

std::size_t Section::tableCount(std::string_view k) const {
  const SchemaKey& e = entry(k);
  const toml::node* n = given(k, e);
  if (!n) return 0;
  const toml::array* arr = n->as_array();
  if (!arr || !std::all_of(arr->begin(), arr->end(), [](const toml::node& x) { return x.is_table(); }))
    fail(k, fmt::format("must be an array of tables ([[{}]] sections)", key(k)));
  if (!e.range.contains(static_cast<double>(arr->size())))
    src_.fail(key(k), arr->empty() ? std::string("[]") : fmt::format("<{} tables>", arr->size()), mustText(e));
  return arr->size();
}

void Section::rejectUnused(std::string_view model) const {
  for (const SchemaKey& e : schemaKeys()) {
    const std::size_t dot = e.path.rfind('.');
    if (e.used_with.empty() || dot == std::string_view::npos || e.path.substr(0, dot) != pattern_) continue;
    const std::string_view k = e.path.substr(dot + 1);
    if (has(k) && !usedWith(e, model)) fail(k, unusedText(e, model));
  }
}

// ---- typed reads ---------------------------------------------------------------

const toml::node* Section::given(std::string_view k, const SchemaKey& e) const {
  const toml::node* n = get(k);
  if (!n && e.def.kind == DefaultKind::Required) fail(k, requiredText(e));
  return n;
}

namespace {

/// The default of an absent key: the entry's value, or the loader's computed one.
template <typename V>
V fallback(const SchemaKey& e, std::optional<V> computed, V from_value) {
  if (e.def.kind == DefaultKind::Value) return from_value;
  if (e.def.kind == DefaultKind::Computed && computed) return *computed;
  throw std::logic_error(fmt::format("scenario loader: no default for '{}'", e.path));
}

}  // namespace

double Section::number(std::string_view k, std::optional<double> computed) const {
  const SchemaKey& e = entry(k);
  const toml::node* n = given(k, e);
  double x = 0.0;
  if (n) {
    const auto v = asDouble(*n);
    if (!v) fail(k, "must be a number");
    if (!std::isfinite(*v)) fail(k, "must be finite");
    x = *v;
  } else {
    x = fallback(e, computed, e.def.number);
  }
  if (!e.range.contains(x)) failAs(k, fmt::format("{:.6g}", x), mustText(e));
  record(k, x);
  return x;
}

int Section::integer(std::string_view k) const {
  const SchemaKey& e = entry(k);
  const toml::node* n = given(k, e);
  if (n && !n->is_integer()) {
    // An integral float is a TOML float, not an integer: say so, with the fix.
    const auto* f = n->as_floating_point();
    if (f && std::isfinite(f->get()) && f->get() == std::floor(f->get()) && std::abs(f->get()) < 1e15)
      fail(k, fmt::format("must be an integer: the file has the float {:.1f}; write {:.0f}", f->get(), f->get()));
    fail(k, "must be an integer");
  }
  const long long x = n ? n->as_integer()->get() : static_cast<long long>(fallback<double>(e, {}, e.def.number));
  if (!e.range.contains(static_cast<double>(x)) || x < INT_MIN || x > INT_MAX) failAs(k, fmt::format("{}", x), mustText(e));
  record(k, x);
  return static_cast<int>(x);
}

std::vector<int> Section::integers(std::string_view k) const {
  const SchemaKey& e = entry(k);
  const toml::node* n = given(k, e);
  std::vector<int> out;
  if (n) {
    const toml::array* arr = n->as_array();
    if (!arr) fail(k, mustText(e));
    for (const toml::node& x : *arr) {
      if (!x.is_integer() || !e.range.contains(static_cast<double>(x.as_integer()->get()))) fail(k, mustText(e));
      out.push_back(static_cast<int>(x.as_integer()->get()));
    }
  }
  record(k, out);
  return out;
}

bool Section::boolean(std::string_view k) const {
  const SchemaKey& e = entry(k);
  const toml::node* n = given(k, e);
  if (n && !n->is_boolean()) fail(k, "must be true or false");
  const bool b = n ? n->as_boolean()->get() : fallback<double>(e, {}, e.def.number) != 0.0;
  record(k, b);
  return b;
}

std::string Section::choice(std::string_view k) const {
  const SchemaKey& e = entry(k);
  const toml::node* n = given(k, e);
  if (n && !n->is_string()) fail(k, "must be a string");
  std::string s = n ? n->as_string()->get() : std::string(fallback<std::string_view>(e, {}, e.def.text));
  if (!isChoice(e, s)) failAs(k, fmt::format("\"{}\"", s), mustText(e));
  record(k, s);
  return s;
}

std::string Section::string(std::string_view k, const std::string& computed) const {
  const SchemaKey& e = entry(k);
  const toml::node* n = given(k, e);
  if (n && !n->is_string()) fail(k, "must be a string");
  std::string s = n ? n->as_string()->get() : fallback<std::string>(e, computed, std::string(e.def.text));
  record(k, s);
  return s;
}

std::optional<double> Section::numberOrAuto(std::string_view k) const {
  const SchemaKey& e = entry(k);
  const toml::node* n = given(k, e);
  const std::string_view fallback_text = e.def.text;
  if (!n || (n->is_string() && n->as_string()->get() == "auto")) {
    if (!n && fallback_text != "auto") throw std::logic_error(fmt::format("scenario loader: no default for '{}'", e.path));
    record(k, "auto");
    return std::nullopt;
  }
  const auto x = asDouble(*n);
  if (!x || !std::isfinite(*x) || !e.range.contains(*x)) fail(k, mustText(e));
  record(k, *x);
  return x;
}

template <int N>
Eigen::Matrix<double, N, 1> Section::vector(std::string_view k, const SchemaKey& e,
                                            std::optional<Eigen::Matrix<double, N, 1>> computed) const {
  const toml::node* n = given(k, e);
  Eigen::Matrix<double, N, 1> v;
  if (n) {
    const auto read = asVector<N>(*n);
    if (!read) fail(k, fmt::format("must be an array of {} finite numbers", N));
    v = *read;
  } else {
    v = fallback(e, computed, Eigen::Matrix<double, N, 1>::Constant(e.def.number).eval());
  }
  for (int i = 0; i < N; ++i)
    if (!e.range.contains(v[i])) failAs(k, fmt::format("[{:.6g}]", fmt::join(v.data(), v.data() + N, ", ")), mustText(e));
  record(k, vectorJson(v));
  return v;
}

Vec3 Section::vec3(std::string_view k, std::optional<Vec3> computed) const {
  return vector<3>(k, entry(k), std::move(computed));
}

Eigen::Vector4d Section::quaternion(std::string_view k) const { return vector<4>(k, entry(k), std::nullopt); }

Mat3 Section::mat3(std::string_view k) const {
  const SchemaKey& e = entry(k);
  const toml::node* n = get(k);
  if (!n) fail(k, requiredText(e));
  const toml::array* rows = n->as_array();
  Mat3 m;
  if (!rows || rows->size() != 3) fail(k, "must be a 3x3 array of finite numbers (3 rows of 3)");
  nlohmann::ordered_json j = nlohmann::ordered_json::array();
  for (int i = 0; i < 3; ++i) {
    const auto row = asVector<3>(*rows->get(static_cast<std::size_t>(i)));
    if (!row) fail(k, "must be a 3x3 array of finite numbers (3 rows of 3)");
    m.row(i) = row->transpose();
    j.push_back(vectorJson(*row));
  }
  record(k, j);
  return m;
}

}  // namespace keepout::detail
