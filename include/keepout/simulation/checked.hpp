#pragma once
// The boundary's side of result.hpp: a refusal from the core or control
// layer becomes std::invalid_argument, with the caller's context in front of
// the layer's reason, for the layers that keep exceptions (sim and above, the
// CLI, Python). The flight layers below never include this.

#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>

#include "keepout/result.hpp"

namespace keepout {

/// "context: reason", or the reason alone without a context.
inline std::string errorMessage(const Error& e, std::string_view context = {}) {
  std::string m(context);
  if (!m.empty()) m += ": ";
  return m + e.message;
}

/// The value of r; throws std::invalid_argument("context: reason") when r
/// holds a refusal.
template <typename T>
T checked(Result<T>&& r, std::string_view context = {}) {
  if (!r.ok()) throw std::invalid_argument(errorMessage(r.error(), context));
  return std::move(r).value();
}

/// Throws std::invalid_argument("context: reason") when s is a refusal.
inline void checked(const Status& s, std::string_view context = {}) {
  if (!s.ok()) throw std::invalid_argument(errorMessage(s.error(), context));
}

}  // namespace keepout
