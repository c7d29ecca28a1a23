// The texts derived from a schema entry (io/schema.hpp): its allowed
// values, its errors, and the settings echo. The table itself is in
// schema.cpp.

#include <fmt/format.h>

#include <algorithm>
#include <limits>
#include <nlohmann/json.hpp>

#include "keepout/io/schema.hpp"
#include "schema_words.hpp"

namespace keepout {

namespace {

using T = ValueType;
// A range end that is no bound (named apart from schema.cpp's kInf: the two
// compile in one unity batch).
constexpr double kNoBound = std::numeric_limits<double>::infinity();

using schema_detail::contains;

std::string num(double x) { return fmt::format("{}", x); }

std::string rangeText(const Range& r) {
  const bool lo = r.lo != -kNoBound, hi = r.hi != kNoBound;
  if (lo && hi)
    return fmt::format("in {}{}, {}{}", r.lo_closed ? '[' : '(', num(r.lo), num(r.hi), r.hi_closed ? ']' : ')');
  if (lo) return fmt::format("{} {}", r.lo_closed ? ">=" : ">", num(r.lo));
  return fmt::format("{} {}", r.hi_closed ? "<=" : "<", num(r.hi));
}

/// A table count: "at most 16", "one or more", "at least 2", "2 to 5".
std::string countText(const Range& r) {
  const double least = r.lo_closed ? r.lo : r.lo + 1;
  if (r.hi == kNoBound) return least == 1 ? std::string("one or more") : fmt::format("at least {}", num(least));
  if (r.lo <= 0) return fmt::format("at most {}", num(r.hi_closed ? r.hi : r.hi - 1));
  return fmt::format("{} to {}", num(r.lo), num(r.hi));
}

/// The words, each in quotes, joined by sep: listed({"a", "b"}, "`", ", ") = "`a`, `b`".
std::string listed(const std::vector<std::string_view>& ws, std::string_view quote, std::string_view sep) {
  std::string s;
  for (std::string_view w : ws) s += fmt::format("{}{}{}{}", s.empty() ? "" : sep, quote, w, quote);
  return s;
}

std::vector<std::string_view> formNames() {
  std::vector<std::string_view> out;
  for (const SchemaKey& f : attitudeForms()) out.push_back(f.path);
  return out;
}

/// "model = \"slew\"" or "model = \"constant\" or \"spin\"".
std::string modelsText(const SchemaKey& k) {
  return fmt::format("{} = {}", k.selector, listed(schemaWords(k.used_with), "\"", " or "));
}

std::string unitSuffix(const SchemaKey& k) { return k.unit.empty() ? "" : fmt::format(" [{}]", k.unit); }

}  // namespace

std::vector<std::string_view> schemaWords(std::string_view list) {
  std::vector<std::string_view> out;
  for (std::size_t from = 0; from < list.size();) {
    const std::size_t end = std::min(list.find(' ', from), list.size());
    out.push_back(list.substr(from, end - from));
    from = end + 1;
  }
  return out;
}

std::string allowedText(const SchemaKey& k) {
  switch (k.type) {
    case T::Enum: return listed(schemaWords(k.choices), "`", ", ");
    case T::NumberOrAuto: return fmt::format("`\"auto\"`, or a number {}", rangeText(k.range));
    case T::TableArray: return k.range.any() ? "" : countText(k.range) + " tables";
    case T::Boolean: return "`true` or `false`";
    case T::Attitude: return "exactly one of " + listed(formNames(), "`", ", ");
    case T::Integer: return "integer " + rangeText(k.range);
    case T::IntegerList: return "integers, each " + rangeText(k.range);
    case T::Vector3:
    case T::Quaternion: return k.range.any() ? "" : "each component " + rangeText(k.range);
    default: return k.range.any() ? "" : rangeText(k.range);
  }
}

std::string mustText(const SchemaKey& k) {
  switch (k.type) {
    case T::Enum: return "must be one of: " + listed(schemaWords(k.choices), "", ", ");
    case T::NumberOrAuto: return fmt::format("must be \"auto\" or a number {}{}", rangeText(k.range), unitSuffix(k));
    case T::TableArray: return fmt::format("must be {} [[{}]] tables", countText(k.range), k.path);
    case T::Integer: return fmt::format("must be an integer {}{}", rangeText(k.range), unitSuffix(k));
    case T::IntegerList: return fmt::format("must be an array of integers, each {}", rangeText(k.range));
    case T::Vector3:
    case T::Quaternion: return fmt::format("each component must be {}{}", rangeText(k.range), unitSuffix(k));
    default: return fmt::format("must be {}{}", rangeText(k.range), unitSuffix(k));
  }
}

std::string requiredText(const SchemaKey& k) {
  std::string s = "required";
  if (!k.used_with.empty()) s += " for " + modelsText(k);
  if (k.type == T::Attitude) return s + ": give exactly one of " + listed(formNames(), "", ", ");
  if (k.type == T::Enum || !k.range.any()) return s + ": " + mustText(k);
  return s + unitSuffix(k);
}

bool isChoice(const SchemaKey& k, std::string_view value) { return contains(k.choices, value); }

bool usedWith(const SchemaKey& k, std::string_view model) { return k.used_with.empty() || contains(k.used_with, model); }

std::string unusedText(const SchemaKey& k, std::string_view model) {
  return fmt::format("not used with {} = \"{}\" (only with {})", k.selector, model, modelsText(k));
}

nlohmann::ordered_json settingsJson(const Scenario& sc, std::string_view table) {
  const nlohmann::ordered_json* at = &sc.settings;
  for (std::size_t from = 0; !table.empty() && from <= table.size();) {
    const std::size_t end = std::min(table.find('.', from), table.size());
    const std::string seg(table.substr(from, end - from));
    if (!at->is_object() || !at->contains(seg)) {
      const SchemaKey* k = findSchemaKey(table);
      return k && k->type == T::TableArray ? nlohmann::ordered_json::array() : nlohmann::ordered_json::object();
    }
    at = &(*at)[seg];
    from = end + 1;
  }
  return *at;
}
}  // namespace keepout
