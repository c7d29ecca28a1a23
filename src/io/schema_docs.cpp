// The key tables of docs/scenario.md, rendered from the schema
// (io/schema.hpp). `make docs-schema` rewrites the marked regions of the doc
// with withSchemaTables(); tests/test_schema.cpp fails when they are stale.

#include <fmt/format.h>

#include <algorithm>
#include <optional>
#include <stdexcept>

#include "keepout/io/schema.hpp"

namespace keepout {

namespace {

std::string_view typeName(ValueType t) {
  switch (t) {
    case ValueType::Number: return "number";
    case ValueType::Integer: return "integer";
    case ValueType::Boolean: return "boolean";
    case ValueType::String:
    case ValueType::Enum: return "string";
    case ValueType::NumberOrAuto: return "`\"auto\"` or number";
    case ValueType::Vector3: return "3-vector";
    case ValueType::Quaternion: return "`[w, x, y, z]`";
    case ValueType::Matrix3: return "3×3 array (rows)";
    case ValueType::Attitude: return "attitude table";
    case ValueType::TableArray: return "array of tables";
    case ValueType::IntegerList: return "integer array";
  }
  return "";
}

/// "model `a`" or "type `a` or `b`": the selector's values of used_with.
std::string models(const SchemaKey& k) {
  std::string s;
  for (std::string_view w : schemaWords(k.used_with)) s += fmt::format("{}`{}`", s.empty() ? "" : " or ", w);
  return fmt::format("{} {}", k.selector, s);
}

std::string defaultText(const SchemaKey& k) {
  if (!k.def.doc.empty()) return std::string(k.def.doc);
  switch (k.def.kind) {
    case DefaultKind::None: return "–";
    case DefaultKind::Required: return k.used_with.empty() ? "**required**" : "**required** for " + models(k);
    case DefaultKind::Computed: return "computed";
    case DefaultKind::Value: break;
  }
  const double x = k.def.number;
  switch (k.type) {
    case ValueType::Boolean: return x != 0.0 ? "`true`" : "`false`";
    case ValueType::Vector3: return fmt::format("`[{}, {}, {}]`", x, x, x);
    case ValueType::Number:
    case ValueType::Integer: return fmt::format("{}", x);
    default: return fmt::format("`\"{}\"`", k.def.text);
  }
}

std::string allowedColumn(const SchemaKey& k) {
  std::string s = allowedText(k);
  if (!k.also.empty()) s = s.empty() ? std::string(k.also) : fmt::format("{}, {}", s, k.also);
  if (s.empty()) s = "any";
  if (!k.used_with.empty()) s += "; only for " + models(k);
  return s;
}

/// A table cell: a '|' would end it, even inside a code span.
std::string cell(std::string_view text) {
  std::string s;
  for (char c : text) s += c == '|' ? std::string("\\|") : std::string(1, c);
  return s;
}

std::string row(const SchemaKey& k) {
  const std::size_t dot = k.path.rfind('.');
  const std::string_view key = dot == std::string_view::npos ? k.path : k.path.substr(dot + 1);
  return fmt::format("| `{}` | {} | {} | {} | {} | {} |\n", key, cell(typeName(k.type)),
                     k.unit.empty() ? "–" : cell(k.unit), cell(defaultText(k)), cell(allowedColumn(k)),
                     cell(k.description));
}

constexpr std::string_view kBegin = "<!-- schema:begin ", kEnd = "<!-- schema:end ", kClose = " -->";

/// The table named by a marker line, or nullopt when the line is not one.
std::optional<std::string> marker(std::string_view line, std::string_view opener) {
  if (!line.starts_with(opener) || !line.ends_with(kClose)) return std::nullopt;
  std::string name(line.substr(opener.size(), line.size() - opener.size() - kClose.size()));
  return name == "root" ? std::string() : name;
}

}  // namespace

std::string schemaMarkdown(std::string_view table) {
  std::string out = "| key | type | unit | default | allowed | meaning |\n| --- | --- | --- | --- | --- | --- |\n";
  const std::span<const SchemaKey> keys = table == "attitude" ? attitudeForms() : schemaKeys();
  bool any = false;
  for (const SchemaKey& k : keys) {
    if (schemaTableOf(k) != table) continue;
    out += row(k);
    any = true;
  }
  if (!any) throw std::invalid_argument(fmt::format("schemaMarkdown: no table '{}' in the schema", table));
  return out;
}

std::string withSchemaTables(std::string_view doc) {
  std::string out;
  std::optional<std::string> open;  // the table whose region is being replaced
  for (std::size_t from = 0; from < doc.size();) {
    const std::size_t nl = std::min(doc.find('\n', from), doc.size());
    const std::string_view line = doc.substr(from, nl - from);
    from = nl + 1;
    if (const auto end = marker(line, kEnd)) {
      if (open != end)
        throw std::invalid_argument(fmt::format("'{}' closes no open schema region", line));
      out += schemaMarkdown(*open);
      open.reset();
    } else if (const auto begin = marker(line, kBegin)) {
      if (open) throw std::invalid_argument(fmt::format("'{}' opens a region inside '{}'", line, *open));
      open = begin;
    } else if (open) {
      continue;  // the old table
    }
    out += line;
    out += '\n';
  }
  if (open) throw std::invalid_argument(fmt::format("the schema region '{}' has no end marker", *open));
  if (!doc.empty() && !doc.ends_with('\n')) out.pop_back();
  return out;
}

}  // namespace keepout
