#include "keepout/simulation/actuator.hpp"

#include "box_actuator.hpp"
#include "wheel_actuator.hpp"

namespace keepout {

// One line per actuator the library builds (docs/architecture.md, "Where a
// new part goes").
std::unique_ptr<Actuator> makeActuator(const Problem& p) {
  if (p.wheels) return std::make_unique<sim::WheelActuator>(p);
  return std::make_unique<sim::BoxActuator>(p);
}

}  // namespace keepout
