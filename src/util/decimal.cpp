#include "relray/util/decimal.h"

#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstring>

namespace relray::util {

namespace {

using u128 = unsigned __int128;

// 10^p for p = 0..38 (10^38 < 2^127).
struct Powers {
  u128 p[39];
  constexpr Powers() : p() {
    p[0] = 1;
    for (int i = 1; i < 39; ++i)
      p[i] = p[i - 1] * 10;
  }
};
constexpr Powers kPow10;

// floor(m 10^p / 2^s), whether the rest is below, at or above half of 2^s (-1, 0, 1) and
// whether it is zero, exactly: m < 2^53 and p <= 38, so m 10^p < 2^180 is hi 2^128 + lo;
// s in [1, 126].
void scaled(std::uint64_t m, int p, int s, std::uint64_t& n, int& half, bool& zero) {
  const u128 t = kPow10.p[p];
  const u128 a = u128(m) * std::uint64_t(t);       // < 2^117
  const u128 b = u128(m) * std::uint64_t(t >> 64); // < 2^116, times 2^64
  const u128 lo = a + (b << 64);                   // mod 2^128
  const u128 hi = (b >> 64) + (lo < a ? 1 : 0);    // the carry
  // n < 2^64 (the caller's range), so only the low 128 bits of the shifted value matter.
  n = std::uint64_t((hi << (128 - s)) | (lo >> s));
  const u128 rest = lo & ((u128(1) << s) - 1), h = u128(1) << (s - 1);
  half = rest < h ? -1 : rest == h ? 0 : 1;
  zero = rest == 0;
}

constexpr std::uint64_t k1e16 = 10000000000000000ull, k1e17 = 100000000000000000ull;

} // namespace

char* format_g17(char* out, double v) {
  std::uint64_t bits = 0;
  std::memcpy(&bits, &v, sizeof bits);
  const int biased = int((bits >> 52) & 0x7ff);
  const double a = std::abs(v);
  // The fast path: normal numbers with |v| in [1e-22, 2^52), so that |v| = m / 2^s with
  // s in [1, 126] (scaled() shifts by s - 1 and 128 - s; at s = 0, |v| in [2^52, 2^53),
  // those shifts would be undefined: UBSan found it) and 16 - k (below) in [0, 38].
  if (!(a >= 1e-22 && a < 4503599627370496.0)) {
    const auto r = std::to_chars(out, out + 32, v, std::chars_format::general, 17);
    return r.ptr;
  }
  const std::uint64_t m = (bits & ((std::uint64_t(1) << 52) - 1)) | (std::uint64_t(1) << 52);
  const int e2 = biased - 1075; // |v| = m 2^e2, m in [2^52, 2^53)
  const int s = -e2;            // in [1, 126]
  // The decimal exponent k of the first digit: log10|v| is in [(e2 + 52) log10(2),
  // (e2 + 53) log10(2)), so floor((e2 + 52) log10 2) is k or k - 1. In integers:
  // 78913 / 2^18 is log10 2 to 2.6e-6 relative, which gives the same floor for
  // |e2 + 52| < 1650 (here it is in [-74, 52]); >> of a negative int rounds down (C++20).
  int k = ((e2 + 52) * 78913) >> 18;
  const int p = 16 - k; // n = |v| 10^p in [1e16, 1e18)
  if (p < 0 || p > 38) {
    const auto r = std::to_chars(out, out + 32, v, std::chars_format::general, 17);
    return r.ptr;
  }
  std::uint64_t n = 0;
  int half = 0;
  bool zero = false;
  scaled(m, p, s, n, half, zero);
  if (n >= k1e17) {
    // One digit too many: drop it into the rounding (the rest below it decides a 5).
    const int r = int(n % 10);
    n /= 10;
    ++k;
    half = r > 5 ? 1 : r < 5 ? -1 : (zero ? 0 : 1);
  }
  // Round to nearest, ties to even (printf's rounding of the exact value).
  if (half > 0 || (half == 0 && (n & 1))) ++n;
  if (n == k1e17) {
    n = k1e16;
    ++k;
  }
  static constexpr char kPairs[] =
      "00010203040506070809101112131415161718192021222324252627282930313233343536373839"
      "40414243444546474849505152535455565758596061626364656667686970717273747576777879"
      "8081828384858687888990919293949596979899";
  // 17 digits: the top nine and the low eight as two independent chains of pairs.
  char d[18];
  std::uint32_t top = std::uint32_t(n / 100000000u), low = std::uint32_t(n % 100000000u);
  for (int i = 16; i >= 10; i -= 2) {
    const std::uint32_t ql = low / 100u, qt = top / 100u;
    const std::uint32_t rl = low - 100u * ql, rt = top - 100u * qt;
    d[i - 1] = kPairs[2 * rl];
    d[i] = kPairs[2 * rl + 1];
    d[i - 9] = kPairs[2 * rt];
    d[i - 8] = kPairs[2 * rt + 1];
    low = ql;
    top = qt;
  }
  d[0] = char('0' + top);
  int nd = 17; // significant digits left after dropping trailing zeros
  while (nd > 1 && d[nd - 1] == '0')
    --nd;
  char* o = out;
  if (std::signbit(v)) *o++ = '-';
  if (k >= -4 && k < 17) {
    // Fixed: k + 1 digits before the point (or "0.000..." for k < 0).
    if (k < 0) {
      *o++ = '0';
      *o++ = '.';
      for (int i = 0; i < -k - 1; ++i)
        *o++ = '0';
      std::memcpy(o, d, std::size_t(nd));
      return o + nd;
    }
    const int whole = k + 1;
    std::memcpy(o, d, std::size_t(whole));
    o += whole;
    if (nd > whole) {
      *o++ = '.';
      std::memcpy(o, d + whole, std::size_t(nd - whole));
      o += nd - whole;
    }
    return o;
  }
  // Exponent: d.ddde-XX (k < -4 here; at least two exponent digits).
  *o++ = d[0];
  if (nd > 1) {
    *o++ = '.';
    std::memcpy(o, d + 1, std::size_t(nd - 1));
    o += nd - 1;
  }
  *o++ = 'e';
  *o++ = k < 0 ? '-' : '+';
  const int x = k < 0 ? -k : k;
  if (x >= 100) *o++ = char('0' + x / 100);
  *o++ = char('0' + x / 10 % 10);
  *o++ = char('0' + x % 10);
  return o;
}

} // namespace relray::util
