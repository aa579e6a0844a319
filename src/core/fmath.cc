// fm::portable: see fmath.h for what is promised. Every constant is written
// as a hexadecimal literal, so it is the same double on every compiler; the
// split constants (ln 2, pi / 2) and the arctangent table were computed to
// 75 digits and rounded once. Series coefficients are 1 / n! and
// (-1)^k / (2k + 1) as correctly rounded divisions of exact integers.
#include "core/fmath.h"

#include <bit>
#include <cstdint>
#include <limits>

namespace waggle::core::fm::portable {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// ln 2 in two parts: the high one has 32 significant bits, so k * kLn2Hi is
// exact for |k| < 2^21.
constexpr double kLn2Hi = 0x1.62e42fee00000p-1;
constexpr double kLn2Lo = 0x1.a39ef35793c76p-33;
constexpr double kInvLn2 = 0x1.71547652b82fep+0;
constexpr double kInvLn10Hi = 0x1.bcb7b1526e50ep-2;
constexpr double kInvLn10Lo = 0x1.95355baaafad3p-57;
constexpr double kSqrtHalf = 0x1.6a09e667f3bcdp-1;

// pi / 2 in three parts of which the first two have 33 significant bits, so
// k * part is exact for |k| < 2^20 (Cody and Waite's reduction).
constexpr double kPio2_1 = 0x1.921fb54400000p+0;
constexpr double kPio2_2 = 0x1.0b4611a600000p-34;
constexpr double kPio2_3 = 0x1.3198a2e037073p-69;
constexpr double kTwoOverPi = 0x1.45f306dc9c883p-1;
constexpr double kPio4 = 0x1.921fb54442d18p-1;
constexpr double kReduceLimit = 0x1.0p20 * 0x1.921fb54442d18p+0;  // 2^20 quarter turns
constexpr double kTwoPi = 0x1.921fb54442d18p+2;

constexpr double kPiHi = 0x1.921fb54442d18p+1;
constexpr double kPiLo = 0x1.1a62633145c07p-53;
constexpr double kPio2Hi = 0x1.921fb54442d18p+0;
constexpr double kPio2Lo = 0x1.1a62633145c07p-54;

// atan(k / 8), k = 0..8, as high and low parts.
constexpr double kAtanHi[9] = {0.0,
                               0x1.fd5ba9aac2f6ep-4,
                               0x1.f5b75f92c80ddp-3,
                               0x1.6f61941e4def1p-2,
                               0x1.dac670561bb4fp-2,
                               0x1.1e00babdefeb4p-1,
                               0x1.4978fa3269ee1p-1,
                               0x1.700a7c5784634p-1,
                               0x1.921fb54442d18p-1};
constexpr double kAtanLo[9] = {0.0,
                               -0x1.cd37686760c17p-59,
                               0x1.8ab6e3cf7afbdp-57,
                               -0x1.c63aae6f6e918p-56,
                               0x1.a2b7f222f65e2p-56,
                               -0x1.928df287a668fp-58,
                               0x1.2419a87f2a458p-56,
                               -0x1.8c34d25aadef6p-56,
                               0x1.1a62633145c07p-55};

constexpr double factorial(int n) {
  double f = 1.0;
  for (int i = 2; i <= n; ++i) f *= i;  // exact up to 22!
  return f;
}
constexpr double inv_factorial(int n) { return 1.0 / factorial(n); }

double pow2(int k) {  // 2^k for normal results
  return std::bit_cast<double>(static_cast<std::uint64_t>(k + 1023) << 52);
}

// x * 2^k for x of order 1, exact unless the result is subnormal (then
// rounded once, by the last multiplication).
double scale(double x, int k) {
  if (k >= -1022 && k <= 1023) return x * pow2(k);
  if (k > 1023) return x * pow2(1023) * pow2(k - 1023 > 1023 ? 1023 : k - 1023);
  const int first = k + 54 < -1022 ? -1022 : k + 54;
  return x * pow2(first) * pow2(k - first < -1022 ? -1022 : k - first);
}

double round_half_up(double x) { return std::floor(x + 0.5); }

// sin and cos of r, |r| <= pi / 4: Taylor series to r^17 and r^18, whose
// first omitted terms are below 2^-62 of the result.
double sin_kernel(double r) {
  const double z = r * r;
  const double s = -inv_factorial(3) +
                   z * (inv_factorial(5) +
                        z * (-inv_factorial(7) +
                             z * (inv_factorial(9) +
                                  z * (-inv_factorial(11) +
                                       z * (inv_factorial(13) + z * (-inv_factorial(15) + z * inv_factorial(17)))))));
  return r + r * (z * s);
}

double cos_kernel(double r) {
  const double z = r * r;
  const double c =
      inv_factorial(4) +
      z * (-inv_factorial(6) +
           z * (inv_factorial(8) +
                z * (-inv_factorial(10) +
                     z * (inv_factorial(12) +
                          z * (-inv_factorial(14) + z * (inv_factorial(16) - z * inv_factorial(18)))))));
  return 1.0 - (0.5 * z - (z * z) * c);
}

// x = q * pi / 2 + r with |r| <= pi / 4 (about), q mod 4 returned.
int reduce(double x, double* r) {
  if (std::fabs(x) <= kPio4) {
    *r = x;
    return 0;
  }
  if (!(std::fabs(x) < kReduceLimit)) x = std::fmod(x, kTwoPi);  // exact; see fmath.h
  const double k = round_half_up(x * kTwoOverPi);
  *r = ((x - k * kPio2_1) - k * kPio2_2) - k * kPio2_3;
  return static_cast<int>(static_cast<std::int64_t>(k) & 3);
}

// atan(t) for 0 <= t <= 1: t is moved to the nearest k / 8, where the
// remainder's arctangent (|u| <= 1/16) needs seven terms.
double atan01(double t) {
  const int k = static_cast<int>(round_half_up(t * 8.0));
  const double c = k / 8.0;
  const double u = k == 0 ? t : (t - c) / (1.0 + c * t);
  const double z = u * u;
  const double p =
      -1.0 / 3.0 + z * (1.0 / 5.0 + z * (-1.0 / 7.0 + z * (1.0 / 9.0 + z * (-1.0 / 11.0 + z * (1.0 / 13.0)))));
  const double a = u + u * (z * p);
  return kAtanHi[k] + (kAtanLo[k] + a);
}

// Double-double products for integer powers: Dekker's exact product.
struct DD {
  double hi, lo;
};

void split(double a, double* hi, double* lo) {
  const double c = 134217729.0 * a;  // 2^27 + 1
  *hi = c - (c - a);
  *lo = a - *hi;
}

DD mul(DD a, DD b) {
  const double p = a.hi * b.hi;
  // Near overflow Dekker's split itself overflows, near underflow the error
  // term does: out there the product goes without it.
  if (!std::isfinite(p) || p == 0.0 || std::fabs(a.hi) > 0x1.0p995 || std::fabs(b.hi) > 0x1.0p995) return {p, 0.0};
  double ah, al, bh, bl;
  split(a.hi, &ah, &al);
  split(b.hi, &bh, &bl);
  double e = ((ah * bh - p) + ah * bl + al * bh) + al * bl;
  e += a.hi * b.lo + a.lo * b.hi;
  const double hi = p + e;
  return {hi, e - (hi - p)};
}

double int_pow(double x, std::uint64_t n) {
  DD r{1.0, 0.0};
  DD b{x, 0.0};
  while (n != 0) {
    if (n & 1) r = mul(r, b);
    n >>= 1;
    if (n != 0) b = mul(b, b);
  }
  return r.lo == 0.0 ? r.hi : r.hi + r.lo;  // keeps the sign of a zero
}

}  // namespace

double exp(double x) {
  if (std::isnan(x)) return x;
  if (x > 0x1.62e42fefa39efp+9) return kInf;     // above log(DBL_MAX)
  if (x < -0x1.74910d52d3051p+9) return 0.0;     // below log of half the least subnormal
  if (std::fabs(x) < 0x1.0p-54) return 1.0 + x;
  const double k = round_half_up(x * kInvLn2);
  const double hi = x - k * kLn2Hi;  // exact
  const double lo = k * kLn2Lo;
  const double r = hi - lo;  // |r| <= ln 2 / 2 (about)
  // e^r - 1 - r = r^2 (1/2 + r/6 + ... + r^11/13!); the first omitted term is
  // below 2^-57 of the result.
  double p = inv_factorial(13);
  for (int n = 12; n >= 2; --n) p = inv_factorial(n) + r * p;
  const double y = 1.0 + (hi - (lo - r * r * p));
  return scale(y, static_cast<int>(k));
}

double log(double x) {
  if (std::isnan(x)) return x;
  if (x < 0.0) return kNaN;
  if (x == 0.0) return -kInf;
  if (std::isinf(x)) return x;
  int e = 0;
  if (x < 0x1.0p-1022) {  // subnormal: make it normal first
    x *= 0x1.0p54;
    e = -54;
  }
  const auto bits = std::bit_cast<std::uint64_t>(x);
  e += static_cast<int>(bits >> 52) - 1022;
  double m = std::bit_cast<double>((bits & 0x000fffffffffffffULL) | 0x3fe0000000000000ULL);  // [0.5, 1)
  if (m < kSqrtHalf) {
    m *= 2.0;
    --e;
  }
  // log(1 + f) = f - hfsq + s (hfsq + R), s = f / (2 + f), R = sum 2 s^2k / (2k + 1).
  const double f = m - 1.0;  // exact
  const double s = f / (2.0 + f);
  const double z = s * s;
  double rp = 2.0 / 21.0;
  for (int k = 9; k >= 1; --k) rp = 2.0 / (2 * k + 1) + z * rp;
  const double big_r = z * rp;
  const double hfsq = 0.5 * f * f;
  const double dk = e;
  return dk * kLn2Hi - ((hfsq - (s * (hfsq + big_r) + dk * kLn2Lo)) - f);
}

double log10(double x) {
  const double l = log(x);
  if (!std::isfinite(l)) return l;
  return l * kInvLn10Hi + l * kInvLn10Lo;
}

double pow(double x, double y) {
  if (y == 0.0 || x == 1.0) return 1.0;
  if (std::isnan(x) || std::isnan(y)) return kNaN;
  if (std::isinf(x) && std::isfinite(y)) {
    const bool odd = std::floor(y) == y && std::fmod(y, 2.0) != 0.0;
    const double m = y > 0.0 ? kInf : 0.0;
    return x < 0.0 && odd ? -m : m;
  }
  const bool integer = std::isfinite(y) && std::floor(y) == y;
  if (integer && std::fabs(y) > 0x1.0p53) x = std::fabs(x);  // such a y is even
  if (integer && std::fabs(y) <= 0x1.0p53) {
    const auto n = static_cast<std::uint64_t>(std::fabs(y));
    const double v = int_pow(x, n);
    return y < 0.0 ? 1.0 / v : v;
  }
  if (std::isinf(y)) {
    const double ax = std::fabs(x);
    if (ax == 1.0) return 1.0;
    return (ax > 1.0) == (y > 0.0) ? kInf : 0.0;
  }
  if (x < 0.0) return kNaN;
  if (x == 0.0) return y > 0.0 ? 0.0 : kInf;
  if (std::isinf(x)) return y > 0.0 ? kInf : 0.0;
  return exp(y * log(x));
}

double sin(double x) {
  if (!std::isfinite(x)) return kNaN;
  if (std::fabs(x) < 0x1.0p-27) return x;  // x^3 / 6 is below half an ulp of x (and -0 stays -0)
  double r = 0.0;
  switch (reduce(x, &r)) {
    case 0: return sin_kernel(r);
    case 1: return cos_kernel(r);
    case 2: return -sin_kernel(r);
    default: return -cos_kernel(r);
  }
}

double cos(double x) {
  if (!std::isfinite(x)) return kNaN;
  double r = 0.0;
  switch (reduce(x, &r)) {
    case 0: return cos_kernel(r);
    case 1: return -sin_kernel(r);
    case 2: return -cos_kernel(r);
    default: return sin_kernel(r);
  }
}

double atan2(double y, double x) {
  if (std::isnan(x) || std::isnan(y)) return kNaN;
  const double ax = std::fabs(x), ay = std::fabs(y);
  const bool left = std::signbit(x);
  double a = 0.0;
  if (ay == 0.0) {
    a = left ? kPiHi : 0.0;
  } else if (ax == 0.0) {
    a = kPio2Hi;
  } else if (std::isinf(ax) || std::isinf(ay)) {
    if (std::isinf(ax) && std::isinf(ay)) a = left ? 3.0 * kPio4 : kPio4;
    else if (std::isinf(ax)) a = left ? kPiHi : 0.0;
    else a = kPio2Hi;
  } else {
    const bool steep = ay > ax;
    a = atan01(steep ? ax / ay : ay / ax);
    if (steep) a = kPio2Hi - (a - kPio2Lo);
    if (left) a = kPiHi - (a - kPiLo);
  }
  return std::copysign(a, y);
}

double hypot(double x, double y) {
  if (std::isinf(x) || std::isinf(y)) return kInf;
  if (std::isnan(x) || std::isnan(y)) return kNaN;
  double a = std::fabs(x), b = std::fabs(y);
  if (a < b) {
    const double t = a;
    a = b;
    b = t;
  }
  if (b == 0.0) return a;
  if (a < 0x1.0p500 && b > 0x1.0p-500) return std::sqrt(a * a + b * b);
  // Scale by a power of two near a's exponent, so neither square leaves the range.
  const int k = static_cast<int>(std::bit_cast<std::uint64_t>(a) >> 52) - 1023;
  const double as = scale(a, -k), bs = scale(b, -k);
  return scale(std::sqrt(as * as + bs * bs), k);
}

}  // namespace waggle::core::fm::portable
