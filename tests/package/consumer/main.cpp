// Links the installed library and evaluates the potential at a known point:
// a rotation of pi/3 about z has Psi_x = 4 sin^2(pi/12).
#include <numbers>
#include <cmath>
#include <cstdio>
#include <keepout/potential/potential.hpp>

int main() {
  const keepout::Mat3 R = keepout::so3::exp(keepout::Vec3(0, 0, std::numbers::pi / 3));
  const keepout::PotentialEval p = keepout::evaluatePotential(R, keepout::ConeSet{}, 20.0, false, true);
  const double expected = 4.0 * std::pow(std::sin(std::numbers::pi / 12), 2);
  std::printf("Psi_x = %.15f (expected %.15f)\n", p.psi_x, expected);
  return std::abs(p.psi_x - expected) < 1e-14 ? 0 : 1;
}
