// The C interface's configs against the C++ ones, in float: keepout.h under
// KEEPOUT_REAL_FLOAT (tests/capi/defaults_tests.inc). A translation unit of
// its own (no unity build): the header is included once per scalar.

#define KEEPOUT_REAL_FLOAT

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <string_view>
#include <type_traits>

#include "keepout/control/gain_table.hpp"
#include "keepout/control/law.hpp"
#include "keepout/keepout.h"

using namespace keepout;

#define KEEPOUT_CAPI_SUITE CApiFloat
#include "capi/defaults_tests.inc"

static_assert(std::is_same_v<keepout_real, float>);
static_assert(sizeof(keepout_law) == KEEPOUT_LAW_STORAGE_BYTES && KEEPOUT_LAW_STORAGE_BYTES == 4096,
              "the float law's storage: half the double one's (docs/c_api.md)");
