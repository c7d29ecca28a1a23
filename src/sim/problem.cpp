#include "keepout/simulation/problem.hpp"

#include <cmath>

namespace keepout {

long SimulationSettings::steps() const { return std::lround(duration / control_period); }

void resolveAutoLambda(Problem& p) { resolveAutoLambda(p.controller, p.cones, p.initial, p.referenceAt(0.0)); }

}  // namespace keepout
