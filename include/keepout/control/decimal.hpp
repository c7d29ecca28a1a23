#pragma once
// A double as decimal text, as printf's "%.<precision>g" writes it, without
// printf: the C interface's error messages name the refused value, and a
// flight build must not pull in the C library's printf, whose conversion of
// a floating-point number allocates (newlib's dtoa) and whose C++
// counterpart, std::to_chars, links the exception runtime on bare metal
// (docs/c_api.md, "Flight builds"). Exact: the digits are those of the
// double's exact binary value, rounded to nearest with ties to even, as
// glibc's printf rounds them (tests/test_capi.cpp compares the two over
// random bit patterns). Nothing allocates; the work is fixed-size integer
// arithmetic on the stack (about 0.5 KiB).

#include <cstddef>

namespace keepout {

/// The text of a double: at most 24 characters ("-1.2345678901234567e-308").
struct DecimalText {
  char text[32] = {};  // NUL-terminated
  int length = 0;      // characters before the NUL
};

/// v as printf("%.<precision>g", v) writes it in the C locale: "nan" or
/// "-nan", "inf" or "-inf", "-0" for negative zero. Domain: precision in
/// [1, 17] (clamped to it).
DecimalText formatGeneral(double v, int precision = 17);

}  // namespace keepout
