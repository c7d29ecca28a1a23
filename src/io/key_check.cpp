// Unknown keys: every key of the file, and every `--set` path, must be a
// leaf of the schema (io/schema.hpp) or a table above one. The error
// suggests the key where it belongs, or the nearest sibling.

#include <algorithm>

#include "loader_parts.hpp"

namespace keepout::detail {

namespace {

/// The distinct next segments of the leaves below prefix ("" = the root).
std::vector<std::string> childrenOf(std::string_view prefix) {
  std::vector<std::string> out;
  for (std::string_view leaf : schemaLeaves()) {
    if (!prefix.empty() && !(leaf.size() > prefix.size() && leaf.starts_with(prefix) && leaf[prefix.size()] == '.'))
      continue;
    const std::string_view rest = prefix.empty() ? leaf : leaf.substr(prefix.size() + 1);
    std::string child(rest.substr(0, rest.find('.')));
    if (std::find(out.begin(), out.end(), child) == out.end()) out.push_back(std::move(child));
  }
  return out;
}

bool isArrayOfTables(std::string_view pattern) {
  const auto c = childrenOf(pattern);
  return c.size() == 1 && c[0] == "#";
}

std::size_t editDistance(std::string_view a, std::string_view b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diag = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t up = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diag + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diag = up;
    }
  }
  return row[b.size()];
}

/// A schema pattern shown to the user: '#' becomes the first index, 0.
std::string shownPattern(std::string_view pattern) {
  std::string s(pattern);
  std::replace(s.begin(), s.end(), '#', '0');
  return s;
}

std::size_t commonPrefix(std::string_view a, std::string_view b) {
  return static_cast<std::size_t>(std::mismatch(a.begin(), a.begin() + static_cast<long>(std::min(a.size(), b.size())),
                                                b.begin()).first - a.begin());
}

/// The leaf named `key` in another section (e.g. `duration` misplaced under
/// [controller]), the one closest to where it was found; "" if none.
std::string_view misplacedLeaf(std::string_view pattern_prefix, std::string_view key) {
  std::string_view best;
  for (std::string_view leaf : schemaLeaves()) {
    const std::size_t dot = leaf.rfind('.');
    const std::string_view last = dot == std::string_view::npos ? leaf : leaf.substr(dot + 1);
    if (last == key && (best.empty() || commonPrefix(leaf, pattern_prefix) > commonPrefix(best, pattern_prefix)))
      best = leaf;
  }
  return best;
}

}  // namespace

bool isLeaf(std::string_view pattern) {
  const auto& leaves = schemaLeaves();
  return std::find(leaves.begin(), leaves.end(), pattern) != leaves.end();
}

bool isKnown(std::string_view pattern) { return isLeaf(pattern) || !childrenOf(pattern).empty(); }

std::string unknownKeyText(std::string_view pattern_prefix, std::string_view display_prefix, std::string_view key) {
  const std::string shown = join(display_prefix, key);
  if (const std::string_view leaf = misplacedLeaf(pattern_prefix, key); !leaf.empty())
    return fmt::format("unknown key '{}'; did you mean '{}'?", shown, shownPattern(leaf));
  const std::vector<std::string> siblings = childrenOf(pattern_prefix);
  if (siblings.empty()) return fmt::format("unknown key '{}': '{}' takes no sub-keys", shown, display_prefix);
  const auto nearest = std::min_element(siblings.begin(), siblings.end(), [&](const auto& x, const auto& y) {
    return editDistance(key, x) < editDistance(key, y);
  });
  return fmt::format("unknown key '{}'; did you mean '{}'?", shown,
                     join(display_prefix, *nearest == "#" ? "0" : *nearest));
}

void checkChildren(const Source& src, const toml::node& node, const std::string& pattern, const std::string& display) {
  if (!isArrayOfTables(pattern)) {
    if (!node.is_table()) src.fail(display, render(node), "must be a table");
    checkKeys(src, *node.as_table(), pattern, display);
    return;
  }
  const toml::array* arr = node.as_array();
  if (!arr) src.fail(display, render(node), fmt::format("must be an array of tables ([[{}]] sections)", display));
  for (std::size_t i = 0; i < arr->size(); ++i) {
    const std::string d = fmt::format("{}.{}", display, i);
    if (!arr->get(i)->is_table()) src.fail(d, render(*arr->get(i)), "must be a table");
    checkKeys(src, *arr->get(i)->as_table(), pattern + ".#", d);
  }
}

void checkKeys(const Source& src, const toml::table& t, const std::string& pattern, const std::string& display) {
  for (auto&& [k, node] : t) {
    const std::string p = join(pattern, k.str());
    if (isLeaf(p)) continue;
    if (!isKnown(p)) src.failLine(unknownKeyText(pattern, display, k.str()));
    checkChildren(src, node, p, join(display, k.str()));
  }
}

}  // namespace keepout::detail
