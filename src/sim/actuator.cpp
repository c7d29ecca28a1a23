#include "keepout/simulation/actuator.hpp"

#include <type_traits>
#include <utility>

#include "library_actuator.hpp"

namespace keepout {

// The library's factory (makeLibraryActuator), behind the interface.
std::unique_ptr<Actuator> makeActuator(const Problem& p) {
  return std::visit(
      [](auto&& a) -> std::unique_ptr<Actuator> {
        return std::make_unique<std::decay_t<decltype(a)>>(std::forward<decltype(a)>(a));
      },
      sim::makeLibraryActuator(p));
}

}  // namespace keepout
