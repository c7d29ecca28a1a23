#include "keepout/control/decimal.hpp"

#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>

namespace keepout {

namespace {

// A non-negative integer of up to kWords 32-bit words, little-endian. 1280
// bits hold every number formed below: m 2^e for the largest double (2^1024),
// m 10^s for the smallest (2^53 10^341 < 2^1186), and 2^1074 shifted by the
// quotient's 62 bits.
constexpr int kWords = 40;

class Big {
 public:
  explicit Big(std::uint64_t v = 0) {
    w_[0] = static_cast<std::uint32_t>(v);
    w_[1] = static_cast<std::uint32_t>(v >> 32);
  }
  void multiply(std::uint32_t k) {
    std::uint64_t carry = 0;
    for (std::uint32_t& x : w_) {
      const std::uint64_t p = static_cast<std::uint64_t>(x) * k + carry;
      x = static_cast<std::uint32_t>(p);
      carry = p >> 32;
    }
  }
  void multiplyPow10(int n) {
    for (; n >= 9; n -= 9) multiply(1000000000u);
    for (; n > 0; --n) multiply(10u);
  }
  void shiftLeft(int bits) {
    const int words = bits / 32, rest = bits % 32;
    for (int i = kWords - 1; i >= 0; --i) {
      const int from = i - words;
      std::uint64_t v = from >= 0 ? static_cast<std::uint64_t>(w_[static_cast<std::size_t>(from)]) << rest : 0;
      if (rest > 0 && from >= 1) v |= w_[static_cast<std::size_t>(from - 1)] >> (32 - rest);
      w_[static_cast<std::size_t>(i)] = static_cast<std::uint32_t>(v);
    }
  }
  /// -1, 0 or 1 as a < b, a == b, a > b.
  static int compare(const Big& a, const Big& b) {
    for (int i = kWords - 1; i >= 0; --i) {
      const std::uint32_t x = a.w_[static_cast<std::size_t>(i)], y = b.w_[static_cast<std::size_t>(i)];
      if (x != y) return x < y ? -1 : 1;
    }
    return 0;
  }
  /// *this -= b. Domain: b <= *this.
  void subtract(const Big& b) {
    std::int64_t borrow = 0;
    for (std::size_t i = 0; i < static_cast<std::size_t>(kWords); ++i) {
      std::int64_t d = static_cast<std::int64_t>(w_[i]) - b.w_[i] - borrow;
      borrow = d < 0 ? 1 : 0;
      if (d < 0) d += std::int64_t{1} << 32;
      w_[i] = static_cast<std::uint32_t>(d);
    }
  }

 private:
  std::array<std::uint32_t, kWords> w_{};
};

// floor(num / den) and whether the remainder is below, at or above den / 2
// (-1, 0, 1). Domain: num < den 2^63.
std::uint64_t divide(Big num, const Big& den, int& half) {
  std::uint64_t q = 0;
  for (int b = 62; b >= 0; --b) {
    Big t = den;
    t.shiftLeft(b);
    if (Big::compare(t, num) <= 0) {
      num.subtract(t);
      q |= std::uint64_t{1} << b;
    }
  }
  num.shiftLeft(1);
  half = Big::compare(num, den);
  return q;
}

// The first `precision` significant digits of v = m 2^e > 0, rounded to
// nearest with ties to even on the exact value, as an integer q in
// [10^(precision-1), 10^precision), and the decimal exponent X of its first
// digit: v ~ q 10^(X - precision + 1).
std::uint64_t leadingDigits(std::uint64_t m, int e, int precision, double v, int& X) {
  std::uint64_t lo = 1;
  for (int i = 1; i < precision; ++i) lo *= 10;
  const std::uint64_t hi = lo * 10;
  X = static_cast<int>(std::floor(std::log10(v)));  // an estimate, corrected below
  for (;;) {
    const int s = precision - 1 - X;  // q = v 10^s
    Big num(m), den(1);
    if (e >= 0) num.shiftLeft(e); else den.shiftLeft(-e);
    if (s >= 0) num.multiplyPow10(s); else den.multiplyPow10(-s);
    int half = 0;
    std::uint64_t q = divide(num, den, half);
    if (q >= hi) { ++X; continue; }
    if (q < lo) { --X; continue; }
    if (half > 0 || (half == 0 && (q & 1u))) ++q;
    if (q == hi) {  // 9.99.. rounded up to 10.0..
      q = lo;
      ++X;
    }
    return q;
  }
}

class Writer {
 public:
  explicit Writer(DecimalText& out) : out_(out) {}
  void put(char c) { out_.text[out_.length++] = c; }
  void put(const char* s) {
    while (*s) put(*s++);
  }
  void exponent(int x) {
    put('e');
    put(x < 0 ? '-' : '+');
    const int a = x < 0 ? -x : x;
    if (a >= 100) put(static_cast<char>('0' + a / 100));
    put(static_cast<char>('0' + a / 10 % 10));
    put(static_cast<char>('0' + a % 10));
  }

 private:
  DecimalText& out_;
};

}  // namespace

DecimalText formatGeneral(double v, int precision) {
  precision = precision < 1 ? 1 : precision > 17 ? 17 : precision;
  DecimalText out;
  Writer w(out);
  std::uint64_t bits = 0;
  std::memcpy(&bits, &v, sizeof bits);
  if (bits >> 63) w.put('-');
  const int biased = static_cast<int>((bits >> 52) & 0x7ff);
  const std::uint64_t frac = bits & ((std::uint64_t{1} << 52) - 1);
  if (biased == 0x7ff) {
    w.put(frac ? "nan" : "inf");
    return out;
  }
  if (biased == 0 && frac == 0) {
    w.put('0');
    return out;
  }
  // v = m 2^e exactly; a subnormal has no implicit bit.
  const std::uint64_t m = biased ? frac | (std::uint64_t{1} << 52) : frac;
  const int e = (biased ? biased : 1) - 1075;
  int X = 0;
  const std::uint64_t q = leadingDigits(m, e, precision, std::fabs(v), X);
  char digits[17] = {};
  std::uint64_t r = q;
  for (int i = precision - 1; i >= 0; --i, r /= 10) digits[i] = static_cast<char>('0' + r % 10);
  int n = precision;  // %g drops trailing zeros (no '#' flag)
  while (n > 1 && digits[n - 1] == '0') --n;
  // C99 7.19.6.1: style e when X < -4 or X >= precision, else style f.
  if (X < -4 || X >= precision) {
    w.put(digits[0]);
    if (n > 1) w.put('.');
    for (int i = 1; i < n; ++i) w.put(digits[i]);
    w.exponent(X);
  } else if (X >= 0) {
    for (int i = 0; i <= X; ++i) w.put(i < n ? digits[i] : '0');
    if (n > X + 1) w.put('.');
    for (int i = X + 1; i < n; ++i) w.put(digits[i]);
  } else {
    w.put("0.");
    for (int i = 0; i < -X - 1; ++i) w.put('0');
    for (int i = 0; i < n; ++i) w.put(digits[i]);
  }
  out.text[out.length] = '\0';
  return out;
}

}  // namespace keepout
