// libFuzzer harness (make fuzz, scripts/fuzz.sh): the C interface
// (keepout.h), in double here and in float (fuzz_capi_float.cpp), as a
// sequence of calls that each input spells out; the contract it asserts is
// in capi_fuzz_body.inc. The first byte picks the scalar.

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

int runCapiFloat(FuzzedDataProvider& in);  // fuzz_capi_float.cpp

#define KEEPOUT_FUZZ_RUN runCapiDouble
#include "capi_fuzz_body.inc"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  FuzzedDataProvider in(data, size);
  return in.ConsumeBool() ? runCapiFloat(in) : runCapiDouble(in);
}
