#pragma once
// The schema's word lists (a key's choices, the models it is used with):
// space-separated words, matched whole. One definition for the table's
// compile-time checks (schema.cpp) and the loader's lookups (schema_text.cpp),
// and the one infinity both write an open end of a range with.

#include <algorithm>
#include <limits>
#include <string_view>

namespace keepout::schema_detail {

/// A range's open end (Range::lo = -kInf, Range::hi = kInf).
inline constexpr double kInf = std::numeric_limits<double>::infinity();

/// Whether word is one of list's space-separated words.
constexpr bool contains(std::string_view list, std::string_view word) {
  for (std::size_t from = 0; from <= list.size();) {
    const std::size_t end = std::min(list.find(' ', from), list.size());
    if (list.substr(from, end - from) == word) return true;
    from = end + 1;
  }
  return false;
}

}  // namespace keepout::schema_detail
