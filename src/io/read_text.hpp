#pragma once
// Private to src/io: the text of an input file (a scenario, a profile), read
// whole but only up to a limit.

#include <cstddef>
#include <string>
#include <string_view>

namespace keepout::detail {

/// The bytes of the file at path. Throws ScenarioError "<path>: cannot open
/// file" for a file that cannot be read or is a directory, and "<path>: the
/// file is larger than <max_bytes> MiB<why>" past max_bytes; `why` says
/// what such a file usually is (docs/scenario.md, "Limits"). It reads in
/// pieces, since a device or a pipe has no size to ask.
std::string readText(const std::string& path, std::size_t max_bytes, std::string_view why);

}  // namespace keepout::detail
