// The C interface's fuzz harness in float: keepout.h under
// KEEPOUT_REAL_FLOAT (the _f32 names), the same calls and contract as in
// double (capi_fuzz_body.inc). A translation unit of its own: the header is
// included once per scalar (no unity build, fuzz/CMakeLists.txt).

#define KEEPOUT_REAL_FLOAT

#include <fuzzer/FuzzedDataProvider.h>
#include <sanitizer/asan_interface.h>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <limits>

#include "keepout/keepout.h"

#define KEEPOUT_FUZZ_RUN runCapiFloat
#include "capi_fuzz_body.inc"
