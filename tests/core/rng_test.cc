#include "core/rng.h"

#include <cmath>
#include <cstdint>
#include <vector>

#include <gtest/gtest.h>

namespace waggle::core {
namespace {

// Golden values: a silent change in stream derivation or in the engine changes
// every run's numbers, so it must fail here first. Update only deliberately.
TEST(Rng, GoldenValuesForFixedSeeds) {
  EXPECT_EQ(stream_key(1, "robot.motion", 0, 0), 1277797888265129226ull);
  Rng a(1, "robot.motion", 0);
  EXPECT_EQ(a.next_u64(), 12407943134228386337ull);
  EXPECT_EQ(a.next_u64(), 1503154191654770349ull);
  Rng b(12345, "channel.bernoulli", 3, 7);
  EXPECT_EQ(b.next_u64(), 16481993722811205884ull);
  Rng c(1, "robot.motion", 0);
  EXPECT_DOUBLE_EQ(c.uniform01(), 0.67263594511035074);
}

TEST(Rng, HashPrimitivesMatchPublishedVectors) {
  // FNV-1a 64 reference vectors, and SplitMix64's first output from state 0.
  EXPECT_EQ(fnv1a64(""), 0xcbf29ce484222325ULL);
  EXPECT_EQ(fnv1a64("a"), 0xaf63dc4c8601ec8cULL);
  EXPECT_EQ(fnv1a64("foobar"), 0x85944171f73967e8ULL);
  EXPECT_EQ(mix64(0), 0xe220a8397b1dcdafULL);
}

TEST(Rng, SameInputsGiveSameStream) {
  Rng a(99, "x", 4, 5);
  Rng b(99, "x", 4, 5);
  for (int i = 0; i < 1000; ++i) ASSERT_EQ(a.next_u64(), b.next_u64());
}

TEST(Rng, StreamsDifferByEveryPartOfTheirName) {
  const std::uint64_t base = Rng(1, "robot.motion", 3, 0).next_u64();
  EXPECT_NE(base, Rng(2, "robot.motion", 3, 0).next_u64());
  EXPECT_NE(base, Rng(1, "robot.comm", 3, 0).next_u64());
  EXPECT_NE(base, Rng(1, "robot.motion", 4, 0).next_u64());
  EXPECT_NE(base, Rng(1, "robot.motion", 3, 1).next_u64());
  // (index, index2) is ordered: the link a->b is not the link b->a.
  EXPECT_NE(Rng(1, "link", 2, 5).next_u64(), Rng(1, "link", 5, 2).next_u64());
}

TEST(Rng, CreatingOtherStreamsDoesNotShiftAStream) {
  Rng alone(5, "stage.a", 1);
  const std::uint64_t first = alone.next_u64();
  Rng other(5, "stage.b", 1);
  for (int i = 0; i < 100; ++i) other.next_u64();
  Rng again(5, "stage.a", 1);
  EXPECT_EQ(again.next_u64(), first);
}

TEST(Rng, IndependentStreamsAreUncorrelated) {
  Rng a(3, "a"), b(3, "b");
  const int n = 200'000;
  double sab = 0, sa = 0, sb = 0, saa = 0, sbb = 0;
  for (int i = 0; i < n; ++i) {
    const double x = a.uniform01(), y = b.uniform01();
    sab += x * y; sa += x; sb += y; saa += x * x; sbb += y * y;
  }
  const double cov = sab / n - (sa / n) * (sb / n);
  const double r = cov / std::sqrt((saa / n - (sa / n) * (sa / n)) * (sbb / n - (sb / n) * (sb / n)));
  // Under independence r ~ N(0, 1/n): 5 sigma = 0.011.
  EXPECT_LT(std::abs(r), 5.0 / std::sqrt(n));
}

struct Moments {
  double mean;
  double var;
};
template <class Draw>
Moments moments(int n, Draw draw) {
  double s = 0, ss = 0;
  for (int i = 0; i < n; ++i) {
    const double x = draw();
    s += x;
    ss += x * x;
  }
  const double m = s / n;
  return {m, ss / n - m * m};
}

// Tolerances: 5 standard errors of the estimated mean (sd / sqrt(n)) and a
// loose relative bound on the variance.
constexpr int kN = 400'000;

TEST(Rng, Uniform01Moments) {
  Rng r(11, "dist.uniform");
  const Moments m = moments(kN, [&] { return r.uniform01(); });
  EXPECT_NEAR(m.mean, 0.5, 5 * std::sqrt(1.0 / 12 / kN));
  EXPECT_NEAR(m.var, 1.0 / 12, 0.002);
  Rng q(11, "dist.uniform.range");
  for (int i = 0; i < 10'000; ++i) {
    const double x = q.uniform01();
    ASSERT_GE(x, 0.0);
    ASSERT_LT(x, 1.0);
  }
}

TEST(Rng, BelowIsUnbiasedAndInRange) {
  Rng r(12, "dist.below");
  const std::uint64_t n = 7;
  std::vector<int> counts(n, 0);
  const int draws = 700'000;
  for (int i = 0; i < draws; ++i) {
    const std::uint64_t k = r.below(n);
    ASSERT_LT(k, n);
    ++counts[k];
  }
  const double expect = draws / 7.0, sd = std::sqrt(draws * (1.0 / 7) * (6.0 / 7));
  for (int c : counts) EXPECT_NEAR(c, expect, 5 * sd);
  // A bound that is not a power of two near 2^63 exercises rejection.
  Rng big(13, "dist.below.big");
  const std::uint64_t bound = (std::uint64_t{1} << 63) + 12345;
  for (int i = 0; i < 1000; ++i) ASSERT_LT(big.below(bound), bound);
  EXPECT_EQ(r.below(1), 0u);
}

TEST(Rng, BetweenIsInclusive) {
  Rng r(14, "dist.between");
  bool saw_lo = false, saw_hi = false;
  for (int i = 0; i < 10'000; ++i) {
    const std::int64_t k = r.between(-2, 2);
    ASSERT_GE(k, -2);
    ASSERT_LE(k, 2);
    saw_lo |= k == -2;
    saw_hi |= k == 2;
  }
  EXPECT_TRUE(saw_lo && saw_hi);
}

TEST(Rng, BernoulliRate) {
  Rng r(15, "dist.bernoulli");
  const double p = 0.3;
  int hits = 0;
  for (int i = 0; i < kN; ++i) hits += r.bernoulli(p) ? 1 : 0;
  EXPECT_NEAR(static_cast<double>(hits) / kN, p, 5 * std::sqrt(p * (1 - p) / kN));
  Rng e(16, "dist.bernoulli.edges");
  for (int i = 0; i < 1000; ++i) {
    ASSERT_FALSE(e.bernoulli(0.0));
    ASSERT_TRUE(e.bernoulli(1.0));
  }
}

TEST(Rng, ExponentialMoments) {
  Rng r(17, "dist.exp");
  const double mean = 2.5;
  const Moments m = moments(kN, [&] { return r.exponential(mean); });
  EXPECT_NEAR(m.mean, mean, 5 * mean / std::sqrt(kN));
  EXPECT_NEAR(m.var, mean * mean, 0.05 * mean * mean);
}

TEST(Rng, NormalMoments) {
  Rng r(18, "dist.normal");
  const Moments m = moments(kN, [&] { return r.normal(3.0, 2.0); });
  EXPECT_NEAR(m.mean, 3.0, 5 * 2.0 / std::sqrt(kN));
  EXPECT_NEAR(m.var, 4.0, 0.05 * 4.0);
}

TEST(Rng, TruncatedNormalMomentsAtZero) {
  // Standard normal truncated to [0, inf): mean sqrt(2/pi), variance 1 - 2/pi.
  Rng r(19, "dist.tnormal");
  const Moments m = moments(kN, [&] { return r.truncated_normal(0.0, 1.0, 0.0, INFINITY); });
  const double pi = std::acos(-1.0);
  EXPECT_NEAR(m.mean, std::sqrt(2 / pi), 5 * std::sqrt((1 - 2 / pi) / kN));
  EXPECT_NEAR(m.var, 1 - 2 / pi, 0.05 * (1 - 2 / pi));
  Rng b(20, "dist.tnormal.bounds");
  for (int i = 0; i < 10'000; ++i) {
    const double x = b.truncated_normal(1.0, 5.0, 0.5, 2.0);
    ASSERT_GE(x, 0.5);
    ASSERT_LE(x, 2.0);
  }
}

}  // namespace
}  // namespace waggle::core
