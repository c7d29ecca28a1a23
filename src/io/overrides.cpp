// `--set key.path=value`: parsing an override and applying it to the parsed
// file before validation. The path must be in the schema; errors in the
// override itself name the override, not the file (docs/scenario.md).

#include <algorithm>
#include <charconv>

#include "loader_parts.hpp"

namespace keepout {

namespace detail {

namespace {

/// The schema pattern of an override path; rejects paths not in the schema.
std::string overridePattern(const Source& src, const std::vector<std::string>& segs) {
  std::string pattern, display;
  for (const std::string& seg : segs) {
    const std::string p = join(pattern, isIndex(seg) ? "#" : seg);
    if (!isKnown(p)) src.failLine(unknownKeyText(pattern, display, seg));
    pattern = p;
    display = join(display, seg);
  }
  return pattern;
}

/// The value text read as TOML (`v = <text>`); a bare string if that fails.
toml::table overrideValue(const std::string& text) {
  try {
    toml::table t = toml::parse("v = " + text);
    if (t.size() == 1 && t.contains("v")) return t;
  } catch (const toml::parse_error&) {
    // not a TOML value: the text itself, e.g. auto or ftsmc-unconstrained
  }
  toml::table t;
  t.insert("v", text);
  return t;
}

std::size_t indexOf(const Source& src, const toml::array& arr, const std::string& seg, const std::string& display) {
  std::size_t i = 0;
  if (std::from_chars(seg.data(), seg.data() + seg.size(), i).ec != std::errc() || i >= arr.size())
    src.failLine(fmt::format("{}: index {} out of range: the file has {} [[{}]] tables (indices from 0)", display,
                             seg, arr.size(), display));
  return i;
}

/// The container (table or array) that holds the last segment, creating
/// missing tables on the way.
toml::node& overrideParent(const Source& src, toml::table& root, const std::vector<std::string>& segs) {
  toml::node* cur = &root;
  std::string display;
  for (std::size_t k = 0; k + 1 < segs.size(); ++k) {
    const std::string& seg = segs[k];
    toml::node* next = nullptr;
    if (toml::array* arr = cur->as_array()) {
      next = arr->get(indexOf(src, *arr, seg, display));
    } else {
      toml::table& t = *cur->as_table();
      if (!t.contains(seg)) {
        if (isIndex(segs[k + 1]))
          src.failLine(fmt::format("{}: the file has no [[{}]] tables", join(display, seg), join(display, seg)));
        t.insert(seg, toml::table{});
      }
      next = t.get(seg);
    }
    display = join(display, seg);
    if (!next->is_table() && !next->is_array())
      src.failLine(fmt::format("'{}' is a value in the file, not a table", display));
    cur = next;
  }
  return *cur;
}

std::string trim(std::string_view s) {
  const auto b = s.find_first_not_of(" \t");
  if (b == std::string_view::npos) return {};
  return std::string(s.substr(b, s.find_last_not_of(" \t") - b + 1));
}

}  // namespace

void applyOverride(toml::table& root, const Override& o) {
  const Source src{fmt::format("--set {}={}", o.path, o.value)};
  const std::vector<std::string> segs = splitPath(o.path);
  const std::string pattern = overridePattern(src, segs);
  toml::table parsed = overrideValue(o.value);
  toml::node& value = *parsed.get("v");
  if (!isLeaf(pattern)) checkChildren(src, value, pattern, o.path);  // a whole table given inline
  toml::node& parent = overrideParent(src, root, segs);
  if (toml::array* arr = parent.as_array()) {
    const std::size_t i = indexOf(src, *arr, segs.back(), o.path.substr(0, o.path.rfind('.')));
    arr->replace(arr->cbegin() + static_cast<long>(i), std::move(value));
  } else {
    parent.as_table()->insert_or_assign(segs.back(), std::move(value));
  }
}

}  // namespace detail

Override parseOverride(const std::string& arg) {
  const std::size_t eq = arg.find('=');
  Override o;
  if (eq != std::string::npos)
    o = {detail::trim(std::string_view(arg).substr(0, eq)), detail::trim(std::string_view(arg).substr(eq + 1))};
  if (eq == std::string::npos || o.path.empty())
    throw ScenarioError(fmt::format("--set {}: expected key.path=value, e.g. controller.alpha=5", arg));
  return o;
}

}  // namespace keepout
