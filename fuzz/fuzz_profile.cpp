// libFuzzer harness (make fuzz, scripts/fuzz.sh): a reference profile's text
// ([desired] model = "table") through the CSV reader, then, when it is
// accepted, the interpolant built and evaluated.
//
// The contract under test: bad text is a ScenarioError (exit 2, one line);
// anything else that escapes, a crash, a sanitizer report or a hang is a
// finding, and so is an accepted profile whose interpolant gives a
// non-finite rate or misses one of its rows.

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string_view>

#include "keepout/io/loader.hpp"
#include "keepout/io/profile.hpp"
#include "keepout/simulation/reference.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  keepout::ReferenceProfile p;
  try {
    p = keepout::parseProfile(text, "fuzz.csv");
  } catch (const keepout::ScenarioError&) {
    return 0;  // refused, as the loader refuses it
  }
  const keepout::ReferenceTrajectory ref = keepout::ReferenceTrajectory::table(p.t_s, p.R_ND, p.omega_D);
  // Every row, and the midpoints of the first few intervals.
  for (std::size_t k = 0; k < p.t_s.size(); ++k) {
    const keepout::AttitudeReference r = ref.at(p.t_s[k]);
    if ((r.R_ND - p.R_ND[k]).cwiseAbs().maxCoeff() > 1e-12) std::abort();  // the row itself
    if (!r.omega_DN_D.allFinite() || !r.omega_dot_DN_D.allFinite()) std::abort();
    if (k + 1 < std::min<std::size_t>(p.t_s.size(), 64)) {
      const keepout::AttitudeReference m = ref.at(0.5 * (p.t_s[k] + p.t_s[k + 1]));
      if (!m.R_ND.allFinite() || !m.omega_DN_D.allFinite() || !m.omega_dot_DN_D.allFinite()) std::abort();
    }
  }
  return 0;
}
