// core::fm: the portable functions against the C library (ulps over random
// samples of each range the model uses, and beyond), their special values,
// a few results pinned bit for bit, and the per-thread mode.
#include "core/fmath.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>
#include <random>
#include <vector>

#include "core/parallel.h"

namespace waggle::core::fm {
namespace {

// Distance in units in the last place, across zero and exponents.
std::int64_t ulps(double a, double b) {
  auto ordered = [](double x) {
    const auto i = std::bit_cast<std::int64_t>(x);
    return i < 0 ? std::numeric_limits<std::int64_t>::min() - i : i;
  };
  const std::int64_t d = ordered(a) - ordered(b);
  return d < 0 ? -d : d;
}

constexpr int kSamples = 200'000;

template <class Draw, class Ours, class Theirs>
std::int64_t worst_ulps(Draw draw, Ours ours, Theirs theirs) {
  std::mt19937_64 gen(20261218);
  std::int64_t worst = 0;
  for (int i = 0; i < kSamples; ++i) {
    const double x = draw(gen);
    const std::int64_t d = ulps(ours(x), theirs(x));
    if (d > worst) worst = d;
  }
  return worst;
}

auto uniform(double lo, double hi) {
  return [=](std::mt19937_64& g) { return std::uniform_real_distribution<double>(lo, hi)(g); };
}
// x = m * 2^e with e uniform over [lo, hi]: every binade alike.
auto binades(int lo, int hi) {
  return [=](std::mt19937_64& g) {
    const double m = std::uniform_real_distribution<double>(1.0, 2.0)(g);
    return std::ldexp(m, std::uniform_int_distribution<int>(lo, hi)(g));
  };
}

TEST(Fmath, ExpWithinTwoUlps) {
  auto ours = [](double x) { return portable::exp(x); };
  auto libm = [](double x) { return std::exp(x); };
  EXPECT_LE(worst_ulps(uniform(-1, 1), ours, libm), 2);
  EXPECT_LE(worst_ulps(uniform(-700, 700), ours, libm), 2);
  EXPECT_LE(worst_ulps(uniform(-745, -708), ours, libm), 2);  // subnormal results
}

TEST(Fmath, LogAndLog10) {
  auto log_ours = [](double x) { return portable::log(x); };
  auto log_libm = [](double x) { return std::log(x); };
  EXPECT_LE(worst_ulps(uniform(0.5, 2), log_ours, log_libm), 2);
  EXPECT_LE(worst_ulps(binades(-1074, 1023), log_ours, log_libm), 2);
  EXPECT_LE(worst_ulps(uniform(0, 1), log_ours, log_libm), 2);  // the random draws' use
  auto l10_ours = [](double x) { return portable::log10(x); };
  auto l10_libm = [](double x) { return std::log10(x); };
  EXPECT_LE(worst_ulps(uniform(1e-4, 1e4), l10_ours, l10_libm), 3);
  EXPECT_LE(worst_ulps(binades(-1000, 1000), l10_ours, l10_libm), 3);
}

TEST(Fmath, SinAndCosWithinTwoUlps) {
  auto s_ours = [](double x) { return portable::sin(x); };
  auto s_libm = [](double x) { return std::sin(x); };
  auto c_ours = [](double x) { return portable::cos(x); };
  auto c_libm = [](double x) { return std::cos(x); };
  for (auto draw : {uniform(-4, 4), uniform(-100, 100), uniform(-1e5, 1e5)}) {
    EXPECT_LE(worst_ulps(draw, s_ours, s_libm), 2);
    EXPECT_LE(worst_ulps(draw, c_ours, c_libm), 2);
  }
  EXPECT_LE(worst_ulps(binades(-1000, -1), s_ours, s_libm), 1);  // tiny: sin x = x
}

TEST(Fmath, Atan2WithinTwoUlps) {
  std::mt19937_64 gen(7);
  std::int64_t worst = 0;
  for (int i = 0; i < kSamples; ++i) {
    const double y = std::uniform_real_distribution<double>(-30, 30)(gen);
    const double x = std::uniform_real_distribution<double>(-30, 30)(gen);
    worst = std::max(worst, ulps(portable::atan2(y, x), std::atan2(y, x)));
    const double ys = std::ldexp(y, std::uniform_int_distribution<int>(-300, 300)(gen));
    worst = std::max(worst, ulps(portable::atan2(ys, x), std::atan2(ys, x)));
  }
  EXPECT_LE(worst, 2);
}

TEST(Fmath, HypotWithinOneUlp) {
  std::mt19937_64 gen(8);
  std::int64_t worst = 0;
  for (int i = 0; i < kSamples; ++i) {
    const double x = std::uniform_real_distribution<double>(-30, 30)(gen);
    const double y = std::uniform_real_distribution<double>(-30, 30)(gen);
    worst = std::max(worst, ulps(portable::hypot(x, y), std::hypot(x, y)));
    const int e = std::uniform_int_distribution<int>(-1070, 1020)(gen);
    const double xs = std::ldexp(x, e), ys = std::ldexp(y, e);
    worst = std::max(worst, ulps(portable::hypot(xs, ys), std::hypot(xs, ys)));
  }
  EXPECT_LE(worst, 1);
}

TEST(Fmath, Pow) {
  std::mt19937_64 gen(9);
  std::int64_t integer = 0, other = 0;
  for (int i = 0; i < kSamples; ++i) {
    // The decay's use: (1 - rho)^age.
    const double keep = std::uniform_real_distribution<double>(0.9, 1.0)(gen);
    const double age = std::uniform_int_distribution<int>(0, 50'000)(gen);
    integer = std::max(integer, ulps(portable::pow(keep, age), std::pow(keep, age)));
    const double x = std::uniform_real_distribution<double>(0.5, 2.0)(gen);
    const double n = std::uniform_int_distribution<int>(-300, 300)(gen);
    integer = std::max(integer, ulps(portable::pow(x, n), std::pow(x, n)));
    // The power-law weights' use: (k + 1)^-p; and logdistance's 10^z.
    const double k = std::uniform_int_distribution<int>(1, 1000)(gen);
    const double p = std::uniform_real_distribution<double>(0.1, 4.0)(gen);
    other = std::max(other, ulps(portable::pow(k, -p), std::pow(k, -p)));
    const double z = std::uniform_real_distribution<double>(-3, 3)(gen);
    other = std::max(other, ulps(portable::pow(10.0, z), std::pow(10.0, z)));
  }
  EXPECT_LE(integer, 2);
  EXPECT_LE(other, 64);
}

TEST(Fmath, SpecialValuesAsTheCLibrarysOnes) {
  const double inf = std::numeric_limits<double>::infinity();
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double max = std::numeric_limits<double>::max();
  const double tiny = std::numeric_limits<double>::denorm_min();
  // NaN for NaN, the same zero or infinity bit for bit, else within 2 ulps
  // (pow's non-integer exponents within 64).
  auto same = [](double a, double b, std::int64_t tolerance = 2) {
    if (std::isnan(a) || std::isnan(b)) return std::isnan(a) && std::isnan(b);
    if (a == 0.0 || b == 0.0 || std::isinf(a) || std::isinf(b)) {
      return std::bit_cast<std::uint64_t>(a) == std::bit_cast<std::uint64_t>(b);
    }
    return ulps(a, b) <= tolerance;
  };
  for (double x : {0.0, -0.0, inf, -inf, nan, 710.0, -746.0, 1e-300}) {
    EXPECT_TRUE(same(portable::exp(x), std::exp(x))) << "exp " << x;
  }
  for (double x : {0.0, -0.0, -1.0, 1.0, inf, nan, tiny, max}) {
    EXPECT_TRUE(same(portable::log(x), std::log(x))) << "log " << x;
    EXPECT_TRUE(same(portable::log10(x), std::log10(x))) << "log10 " << x;
  }
  for (double x : {0.0, -0.0, inf, -inf, nan}) {
    EXPECT_TRUE(same(portable::sin(x), std::sin(x))) << "sin " << x;
    EXPECT_TRUE(same(portable::cos(x), std::cos(x))) << "cos " << x;
  }
  const double edges[] = {0.0, -0.0, 1.0, -1.0, inf, -inf, nan, max, tiny};
  for (double y : edges) {
    for (double x : edges) {
      EXPECT_TRUE(same(portable::atan2(y, x), std::atan2(y, x))) << "atan2 " << y << " " << x;
      EXPECT_TRUE(same(portable::hypot(y, x), std::hypot(y, x))) << "hypot " << y << " " << x;
    }
  }
  const double bases[] = {0.0, -0.0, 1.0, -1.0, 2.0, -2.0, 0.5, inf, -inf, nan, max};
  const double exps[] = {0.0, 1.0, -1.0, 2.0, 3.0, -3.0, 0.5, -0.5, 1e300, -1e300, inf, -inf, nan};
  for (double b : bases) {
    for (double e : exps) {
      // exp(y log x)'s error grows with |y log x| (fmath.h): not at 355.
      if (b == max && std::fabs(e) == 0.5) continue;
      EXPECT_TRUE(same(portable::pow(b, e), std::pow(b, e), 64)) << "pow " << b << " " << e;
    }
  }
}

// The portable results themselves, bit for bit: they must not move with the
// compiler, its flags or the machine. Beside each, how it compares with the
// value computed to 75 digits and rounded once.
TEST(Fmath, BitsArePinned) {
  auto bits = [](double x) { return std::bit_cast<std::uint64_t>(x); };
  EXPECT_EQ(bits(portable::exp(1.0)), 0x4005bf0a8b14576aull);            // e, one ulp above
  EXPECT_EQ(bits(portable::log(10.0)), 0x40026bb1bbb55516ull);           // correctly rounded
  EXPECT_EQ(bits(portable::sin(2.5)), 0x3fe326af0dcfcab0ull);            // one ulp below
  EXPECT_EQ(bits(portable::cos(1.0)), 0x3fe14a280fb5068cull);            // correctly rounded
  EXPECT_EQ(bits(portable::atan2(1.0, 3.0)), 0x3fd4978fa3269ee1ull);     // correctly rounded
  EXPECT_EQ(bits(portable::hypot(3.0, 4.0)), 0x4014000000000000ull);     // 5
  EXPECT_EQ(bits(portable::pow(0.999, 5000.0)), 0x3f7b8798c0f74e0cull);  // correctly rounded
}

TEST(Fmath, ModeIsPerThreadAndHandedToAWorkerPool) {
  EXPECT_EQ(mode(), Mode::kPortable);  // the default
  const double x = 0.7390851332151607;  // any argument
  EXPECT_EQ(std::bit_cast<std::uint64_t>(fm::sin(x)), std::bit_cast<std::uint64_t>(portable::sin(x)));
  {
    const ModeScope scope(Mode::kLibm);
    EXPECT_EQ(mode(), Mode::kLibm);
    EXPECT_EQ(std::bit_cast<std::uint64_t>(fm::sin(x)), std::bit_cast<std::uint64_t>(std::sin(x)));
    WorkerPool pool(3);
    std::vector<int> seen(3, -1);
    pool.run(3, [&](int b, int e) {
      for (int i = b; i < e; ++i) seen[static_cast<std::size_t>(i)] = static_cast<int>(mode());
    });
    for (int m : seen) EXPECT_EQ(m, static_cast<int>(Mode::kLibm));
  }
  EXPECT_EQ(mode(), Mode::kPortable);
}

}  // namespace
}  // namespace waggle::core::fm
