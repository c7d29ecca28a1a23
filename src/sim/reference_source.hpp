#pragma once
// The reference R_ND(t) as the simulator reads it (the law at the control
// instants and at its internal state's RK4 stages; the metrics at the
// control instants). A static reference (holds only, as in the paper's
// examples) is the same at every instant, bit for bit: it is evaluated
// once. Always inlined: out of line, the loop's copy of the reference went
// through a call, and the 1 kHz run took 10 % longer.

#include "keepout/platform.hpp"
#include "keepout/simulation/problem.hpp"

namespace keepout::sim {

class ReferenceSource {
 public:
  /// The problem must outlive it.
  explicit ReferenceSource(const Problem& p) : p_(p), static_(p.reference.isStatic()), ref0_(p.referenceAt(0.0)) {}
  /// R_ND(t) and its rates. Domain: finite t [s].
  KEEPOUT_ALWAYS_INLINE AttitudeReference operator()(double t) const { return static_ ? ref0_ : p_.referenceAt(t); }

 private:
  const Problem& p_;
  bool static_;
  AttitudeReference ref0_;
};

}  // namespace keepout::sim
