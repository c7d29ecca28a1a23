// The two entry points of keepout.h that carry no scalar, one for both
// scalars (c_api.cpp and c_api_float.cpp hold the others).
#include "keepout/keepout.h"

#include "keepout/potential/potential.hpp"

using namespace keepout;

extern "C" {

const char* keepout_version(void) noexcept { return KEEPOUT_VERSION; }

const char* keepout_status_string(std::int32_t status) noexcept {
  // An int, not the enum: C may pass any value, which the C++ enum (without
  // a fixed underlying type) cannot hold; UBSan found it.
  switch (status) {
    case KEEPOUT_OK:
    case KEEPOUT_ANTIPODAL:
    case KEEPOUT_INSIDE_CONE:
    case KEEPOUT_PSI_MAX_REACHED:
    case KEEPOUT_NON_FINITE: return toString(static_cast<DomainStatus>(status));
    case KEEPOUT_INVALID_ARGUMENT: return "invalid_argument";
    case KEEPOUT_NULL_POINTER: return "null_pointer";
    case KEEPOUT_NOT_INITIALISED: return "not_initialised";
    case KEEPOUT_WRONG_LAW: return "wrong_law";
  }
  return "unknown";
}

}  // extern "C"
