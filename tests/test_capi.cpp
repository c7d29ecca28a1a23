// The C interface's configs against the C++ ones, in double
// (tests/capi/defaults_tests.inc), and the decimal text of its messages
// against printf's. Built without exceptions (tests/CMakeLists.txt).

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <random>
#include <string_view>

#include "keepout/control/decimal.hpp"
#include "keepout/control/gain_table.hpp"
#include "keepout/control/law.hpp"
#include "keepout/keepout.h"

using namespace keepout;

#define KEEPOUT_CAPI_SUITE CApi
#include "capi/defaults_tests.inc"

// formatGeneral is printf's "%.*g" without printf (the C interface's
// messages): glibc's printf is the oracle, over random bit patterns of every
// kind (normal, subnormal, zero, infinite, NaN), every precision, and the
// rounding cases of short decimals.
TEST(CApi, DecimalTextIsPrintfs) {
  std::mt19937_64 rng(20240611);
  const auto check = [](double v, int precision) {
    char expected[64];
    std::snprintf(expected, sizeof expected, "%.*g", precision, v);
    const DecimalText got = formatGeneral(v, precision);
    EXPECT_STREQ(got.text, expected) << std::hexfloat << v << " at precision " << precision;
    EXPECT_EQ(got.length, static_cast<int>(std::strlen(expected)));
  };
  for (int k = 0; k < 100000; ++k) {
    std::uint64_t bits = rng();
    if (k % 4 == 1) bits &= 0x800f'ffff'ffff'ffffULL | ((rng() % 64) << 52);  // subnormal and tiny
    if (k % 4 == 2) {  // a short decimal: ties and carries in the last kept digit
      const double d = static_cast<double>(static_cast<std::int64_t>(rng() % 2000001) - 1000000) /
                       static_cast<double>(1 + rng() % 1000);
      std::memcpy(&bits, &d, sizeof bits);
    }
    double v;
    std::memcpy(&v, &bits, sizeof v);
    check(v, k % 3 == 0 ? 17 : 1 + static_cast<int>(rng() % 17));
  }
  for (double v : {0.0, -0.0, 0.5, 1.5, 2.5, 9.5, 0.1, 1e-9, 5e-324, 2.2250738585072014e-308, 1.7976931348623157e308,
                   1e16, 1e17, 123456789012345678.0, 1e-4, 1e-5, 999999.5, static_cast<double>(INFINITY),
                   -static_cast<double>(INFINITY), static_cast<double>(NAN), -static_cast<double>(NAN)})
    for (int p = 1; p <= 17; ++p) check(v, p);
}
