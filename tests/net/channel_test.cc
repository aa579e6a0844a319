// Every channel stage and the parser, one section per stage. Long because
// each stage's statistics are checked against closed forms; the sections
// share the helpers at the top, so they stay one file.

#include "net/channel.h"
#include "net/stages/stage_kit.h"

#include <fstream>
#include <iterator>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <limits>
#include <numbers>
#include <vector>

namespace waggle::net {
namespace {

using ::testing::HasSubstr;

constexpr std::uint64_t kSeed = 20240611;
const Frame kFrame = {0x11, 0x2a, 0x03, 0x00, 0x07, 0x80};

std::unique_ptr<Channel> make(std::string_view spec, std::uint64_t seed = kSeed) {
  auto c = parse_channel(spec);
  c->reset(seed);
  return c;
}

Verdict eval(Channel& c, NodeId s, NodeId r, double d_m = 1.0, core::Time now = {}) {
  Verdict v;
  v.bytes = kFrame;
  c.evaluate(LinkInput{s, r, d_m * d_m, now}, v);
  return v;
}

// Binomial tolerance: `sigmas` standard deviations of a count of n trials at p.
double binomial_tol(double n, double p, double sigmas = 5.0) {
  return sigmas * std::sqrt(n * p * (1 - p));
}

double phi(double z) { return 0.5 * std::erfc(-z / std::numbers::sqrt2); }

// ---------------------------------------------------------------------------
// Parsing

TEST(ChannelParse, IdealIsUnitDiskTwoMetresOneTick) {
  auto c = parse_channel("ideal");
  EXPECT_EQ(c->describe(), "range(2) | delay(const, 200ms)");
  EXPECT_DOUBLE_EQ(c->reach_m(), 2.0);
  EXPECT_TRUE(c->deterministic());
  EXPECT_EQ(c->constant_latency(), core::Time::ms(200));
  EXPECT_EQ(c->collide_airtime(), core::Time{});
}

TEST(ChannelParse, DefaultsFollowTheCaller) {
  auto c = parse_channel("ideal", ChannelDefaults{3.5, core::Time::ms(100)});
  EXPECT_EQ(c->describe(), "range(3.5) | delay(const, 100ms)");
}

TEST(ChannelParse, MissingRangeAndDelayAreFilledIn) {
  EXPECT_EQ(parse_channel("bernoulli(0.1)")->describe(),
            "range(2) | bernoulli(0.1) | delay(const, 200ms)");
  EXPECT_EQ(parse_channel("collide(1ms)")->describe(),
            "range(2) | delay(const, 200ms) | collide(1ms)");
  EXPECT_EQ(parse_channel("ideal | delay(exp, 5ms)")->describe(), "range(2) | delay(exp, 5ms)");
  EXPECT_EQ(parse_channel("logdistance(2, 3, 0)")->describe(),
            "logdistance(2, 3, 0, 2) | delay(const, 200ms)");
}

TEST(ChannelParse, CanonicalFormParsesBackToItself) {
  const char* specs[] = {
      "range(2) | bernoulli(0.1) | delay(const, 200ms)",
      "  range( 2.5m ) |bernoulli(p=0.25)|gilbert(0.01,0.3)| corrupt(0.1, 3) | duplicate(0.2, "
      "extra=3ms) "
      "| delay(uniform, 0, 10ms) | delay(normal, mean=1ms, sd=200us) | delay(exp, 1.5s) | "
      "collide(500us)",
      "logdistance(d50=2, n=2.5, sigma=3dB) | gilbert(loss=0.3, burst=5)",
  };
  for (const char* s : specs) {
    const std::string canon = parse_channel(s)->describe();
    EXPECT_EQ(parse_channel(canon)->describe(), canon) << s;
  }
  EXPECT_EQ(parse_channel(specs[1])->describe(),
            "range(2.5) | bernoulli(0.25) | gilbert(0.01, 0.3, 0, 1) | corrupt(0.1, 3) | "
            "duplicate(0.2, 3ms) | delay(uniform, 0s, 10ms) | delay(normal, 1ms, 200us) | "
            "delay(exp, 1.5s) | "
            "collide(500us)");
}

TEST(ChannelParse, GilbertMeanLossBurstForm) {
  // loss 0.3, burst 5: r = 1/5, p = 0.3 * 0.2 / 0.7 = 0.0857..., h = 0, k = 1.
  const std::string d = parse_channel("gilbert(loss=0.3, burst=5)")->stage(1).describe();
  EXPECT_THAT(d, ::testing::StartsWith("gilbert(0.085714285714285"));
  EXPECT_THAT(d, ::testing::EndsWith(", 0.2, 0, 1)"));
}

TEST(ChannelParse, TimeUnits) {
  EXPECT_EQ(parse_channel("delay(const, 7ns)")->constant_latency(), core::Time::ns(7));
  EXPECT_EQ(parse_channel("delay(const, 7us)")->constant_latency(), core::Time::us(7));
  EXPECT_EQ(parse_channel("delay(const, 7ms)")->constant_latency(), core::Time::ms(7));
  EXPECT_EQ(parse_channel("delay(const, 1.5s)")->constant_latency(), core::Time::ms(1500));
  EXPECT_EQ(parse_channel("delay(const, 0)")->constant_latency(), core::Time{});
}

struct BadSpec {
  const char* spec;
  std::size_t column;
  const char* says;
};

class ChannelParseError : public ::testing::TestWithParam<BadSpec> {};

TEST_P(ChannelParseError, PointsAtTheOffendingPart) {
  const BadSpec& b = GetParam();
  try {
    parse_channel(b.spec);
    FAIL() << "accepted: " << b.spec;
  } catch (const ChannelSpecError& e) {
    EXPECT_EQ(e.column(), b.column) << e.what();
    EXPECT_THAT(e.message(), HasSubstr(b.says)) << e.what();
    EXPECT_EQ(e.spec(), b.spec);
    // what() quotes the spec and puts a caret under the column.
    const std::string w = e.what();
    EXPECT_THAT(w, HasSubstr(std::string("\n  ") + b.spec + "\n"));
    const std::string caret_line = w.substr(w.rfind('\n') + 1);
    EXPECT_EQ(caret_line.find('^'), 2 + b.column - 1) << w;
  }
}

INSTANTIATE_TEST_SUITE_P(
    Specs, ChannelParseError,
    ::testing::Values(
        BadSpec{"", 1, "empty spec"}, BadSpec{"   ", 1, "empty spec"},
        BadSpec{"range(2) | bernuolli(0.1)", 12, "unknown stage \"bernuolli\""},
        BadSpec{"range(2) | | bernoulli(0.1)", 12, "empty stage"},
        BadSpec{"range(2) |", 11, "empty stage"}, BadSpec{"range()", 7, "missing parameter \"r\""},
        BadSpec{"range", 6, "missing parameter \"r\""}, BadSpec{"range(-1)", 7, "out of range"},
        BadSpec{"range(0)", 7, "out of range"}, BadSpec{"range(2km)", 7, "bad unit \"km\""},
        BadSpec{"range(two)", 7, "expects a number"},
        BadSpec{"range(2, 3)", 10, "too many parameters"}, BadSpec{"range(2", 8, "missing ')'"},
        BadSpec{"range(2))", 9, "unmatched ')'"}, BadSpec{"range 2", 7, "expected '('"},
        BadSpec{"bernoulli(1.5)", 11, "out of range [0, 1]"},
        BadSpec{"bernoulli(nan)", 11, "finite"},
        BadSpec{"bernoulli(p=0.1, q=2)", 18, "unknown parameter \"q\""},
        BadSpec{"bernoulli(0.1, p=0.2)", 16, "given twice"},
        BadSpec{"bernoulli(p=0.1, 0.2)", 18, "positional parameter after a named one"},
        BadSpec{"delay(const, 200)", 14, "needs a time unit"},
        BadSpec{"delay(const, 200xs)", 14, "bad unit \"xs\""},
        BadSpec{"delay(const, -1ms)", 14, ">= 0"},
        BadSpec{"delay(const, 2e6s)", 14, "too large (at most 1000000s)"},
        BadSpec{"delay(warp, 1ms)", 7, "unknown kind \"warp\""},
        BadSpec{"delay(uniform, 5ms, 1ms)", 21, "must be >= lo"},
        BadSpec{"delay(exp, 0)", 12, "> 0"},
        BadSpec{"delay(normal, 1ms)", 18, "missing parameter \"sd\""},
        BadSpec{"gilbert(0, 0.5)", 9, "out of range (0, 1]"},
        BadSpec{"gilbert(loss=0.3, burst=5, p=0.1)", 1, "not both"},
        BadSpec{"gilbert(loss=0.9, burst=1)", 1, "raise the burst length"},
        BadSpec{"gilbert(loss=1, burst=3)", 14, "out of range (0, 1)"},
        BadSpec{"gilbert(loss=0.2, burst=0.5)", 25, "out of range [1, inf)"},
        BadSpec{"corrupt(0.1, 257)", 14, "out of range [1, 256]"},
        BadSpec{"corrupt(0.1, 1.5)", 14, "expects an integer"},
        BadSpec{"collide(1ms) | bernoulli(0.1)", 1, "collide must be the last stage"},
        BadSpec{"collide(0)", 9, "> 0"}, BadSpec{"ideal(3)", 7, "takes no parameters"},
        BadSpec{"logdistance(2, 0)", 16, "out of range"},
        BadSpec{"range(2) | bernoulli(0.1) delay(const, 1ms)", 26, "unexpected text after ')'"}));

// The limit counts the stages a spec writes, whatever the parser adds (range
// in front, delay at the end), and the message says so.
TEST(ChannelParse, StageLimitCountsTheStagesWritten) {
  auto spec_of = [](int n, std::string_view stage) {
    std::string out;
    for (int i = 0; i < n; ++i) out += (i > 0 ? " | " : "") + std::string(stage);
    return out;
  };
  // 253 written: accepted with or without the stages the parser adds.
  EXPECT_EQ(parse_channel(spec_of(253, "bernoulli(0)"))->stage_count(), 255u);
  EXPECT_EQ(parse_channel("range(2) | " + spec_of(251, "bernoulli(0)") + " | delay(const, 1ms)")
                ->stage_count(),
            253u);
  EXPECT_EQ(parse_channel(spec_of(252, "bernoulli(0)") + " | collide(1ms)")->stage_count(), 255u);
  // 254 written: refused, pointing at the 254th, whatever they are.
  for (const std::string& spec :
       {spec_of(254, "bernoulli(0)"),
        "range(2) | " + spec_of(252, "bernoulli(0)") + " | delay(const, 1ms)",
        spec_of(300, "ideal")}) {
    try {
      parse_channel(spec);
      ADD_FAILURE() << "accepted " << spec.size() << " characters";
    } catch (const ChannelSpecError& e) {
      EXPECT_THAT(e.message(), HasSubstr("too many stages")) << e.message();
      EXPECT_THAT(e.message(), HasSubstr("at most 253")) << e.message();
      std::size_t at = 0;  // where the 254th stage starts
      for (int i = 0; i < 253; ++i) at = spec.find(" | ", at) + 3;
      EXPECT_EQ(e.column(), at + 1) << e.message();
    }
  }
}

// gilbert(loss, burst) whose P(good->bad) = loss / (burst (1 - loss))
// underflows to 0 was accepted as a chain that never loses, and its describe()
// ("gilbert(0, ...)") did not parse back. It is refused.
TEST(ChannelParse, GilbertLossBurstUnderflowIsRefused) {
  try {
    parse_channel("gilbert(loss=1e-300, burst=1e300)");
    ADD_FAILURE() << "accepted";
  } catch (const ChannelSpecError& e) {
    EXPECT_THAT(e.message(), HasSubstr("P(good->bad) = 0")) << e.message();
    EXPECT_EQ(e.column(), 1u);
  }
  // Tiny but representable probabilities still parse, and round-trip.
  const std::string d = parse_channel("gilbert(loss=1e-200, burst=1e100)")->describe();
  EXPECT_EQ(parse_channel(d)->describe(), d);
}

// logdistance without max whose default cut-off d50 10^(4.75 sigma / (10 n))
// overflowed to infinity was accepted with max = inf, and its describe()
// ("logdistance(2, 0.001, 30, inf)") did not parse back. It is refused unless
// max is given.
TEST(ChannelParse, LogDistanceInfiniteDefaultCutoffIsRefused) {
  for (const char* spec : {"logdistance(2, 0.001, 30)", "logdistance(1e-200, 1e-300, 1e300)"}) {
    try {
      parse_channel(spec);
      ADD_FAILURE() << "accepted " << spec;
    } catch (const ChannelSpecError& e) {
      EXPECT_THAT(e.message(), HasSubstr("give max")) << e.message();
    }
  }
  auto c = parse_channel("logdistance(2, 0.001, 30, max=50)");
  EXPECT_EQ(c->reach_m(), 50.0);
  EXPECT_EQ(parse_channel(c->describe())->describe(), c->describe());
}

// A positive time below half a nanosecond ("delay(exp, 1e-308ms)",
// "collide(0.4ns)") passed the > 0 check and then rounded to 0 ns: an
// exponential of mean 0, or a collide stage without airtime, whose describe()
// ("delay(exp, 0s)") did not parse back. It is refused like 0.
TEST(ChannelParse, PositiveTimeRoundingToZeroIsRefused) {
  for (const char* spec : {"delay(exp, 1e-308ms)", "delay(exp,01e-308ms)", "collide(0.4ns)"}) {
    try {
      parse_channel(spec);
      ADD_FAILURE() << "accepted " << spec;
    } catch (const ChannelSpecError& e) {
      EXPECT_THAT(e.message(), HasSubstr("must be > 0")) << e.message();
    }
  }
  EXPECT_EQ(parse_channel("collide(0.6ns)")->collide_airtime(), core::Time::ns(1));
  // Times that may be 0 still round there.
  EXPECT_EQ(parse_channel("delay(const, 0.4ns)")->constant_latency(), core::Time{});
}

TEST(ChannelParse, KnownStagesListEveryFactory) {
  for (const StageInfo& s : known_stages()) {
    if (s.name == "ideal") continue;
    // Each known name is accepted by the parser (its error, if any, is about parameters).
    try {
      parse_channel(std::string(s.name) + "()");
    } catch (const ChannelSpecError& e) {
      EXPECT_THAT(e.message(), ::testing::Not(HasSubstr("unknown stage"))) << s.name;
    }
  }
}

// Every registered stage: its example parses and round-trips through
// describe(), it is listed by known_stages() in registry order, and
// net/channel.h's grammar table documents it.
TEST(ChannelRegistry, EveryStageIsDocumentedAndItsExampleRoundTrips) {
  std::ifstream header(std::string(WAGGLE_SOURCE_DIR) + "/net/channel.h");
  const std::string doc((std::istreambuf_iterator<char>(header)), std::istreambuf_iterator<char>());
  ASSERT_FALSE(doc.empty());
  const auto& entries = stage_registry();
  ASSERT_EQ(entries.size(), known_stages().size());
  for (std::size_t i = 0; i < entries.size(); ++i) {
    const StageEntry& e = *entries[i];
    SCOPED_TRACE(std::string(e.name));
    EXPECT_EQ(known_stages()[i].name, e.name);
    EXPECT_FALSE(e.synopsis.empty());
    EXPECT_EQ(find_stage(e.name), &e);
    EXPECT_NE(doc.find("//   " + std::string(e.name)), std::string::npos) << "not in channel.h's table";
    const auto channel = parse_channel(e.example);
    const std::string canonical = channel->describe();
    EXPECT_EQ(parse_channel(canonical)->describe(), canonical);
    // The stage itself is in the pipeline (ideal becomes range).
    bool found = false;
    for (std::size_t k = 0; k < channel->stage_count(); ++k)
      found = found || channel->stage(k).name() == (e.name == "ideal" ? "range" : e.name);
    EXPECT_TRUE(found);
  }
  EXPECT_EQ(find_stage("nosuch"), nullptr);
}

// ---------------------------------------------------------------------------
// Range

TEST(ChannelRange, ExactlyAtJustBelowJustAbove) {
  auto c = make("range(2) | delay(const, 0)");
  EXPECT_FALSE(eval(*c, 0, 1, 2.0).delivered);                      // exactly r: out (ARGoS: d < r)
  EXPECT_TRUE(eval(*c, 0, 1, std::nextafter(2.0, 0.0)).delivered);  // just below
  EXPECT_FALSE(eval(*c, 0, 1, std::nextafter(2.0, 3.0)).delivered);  // just above
  EXPECT_TRUE(eval(*c, 0, 1, 0.0).delivered);
  const Verdict v = eval(*c, 0, 1, 2.0);
  EXPECT_EQ(v.cause, 0);
}

// ---------------------------------------------------------------------------
// Bernoulli

TEST(ChannelBernoulli, LossRateMatchesP) {
  auto c = make("bernoulli(0.1)");
  const int n = 200'000;
  int lost = 0;
  for (int i = 0; i < n; ++i) {
    const Verdict v = eval(*c, 3, 4);
    if (!v.delivered) {
      ++lost;
      ASSERT_EQ(v.cause, 1);  // range is stage 0
    }
  }
  EXPECT_NEAR(lost, 0.1 * n, binomial_tol(n, 0.1));
}

TEST(ChannelBernoulli, ZeroAndOneAreExact) {
  auto never = make("bernoulli(0)");
  auto always = make("bernoulli(1)");
  for (int i = 0; i < 10'000; ++i) {
    ASSERT_TRUE(eval(*never, 0, 1).delivered);
    ASSERT_FALSE(eval(*always, 0, 1).delivered);
  }
}

std::vector<bool> losses(Channel& c, NodeId s, NodeId r, int n) {
  std::vector<bool> out;
  for (int i = 0; i < n; ++i) out.push_back(!eval(c, s, r).delivered);
  return out;
}

TEST(ChannelStreams, LinksAreIndependent) {
  // At p = 0.5, two independent links agree on about half the packets.
  auto c = make("bernoulli(0.5)");
  const int n = 100'000;
  // Interleave the links, so shared state would show.
  std::vector<bool> a, b, back;
  for (int i = 0; i < n; ++i) {
    a.push_back(!eval(*c, 0, 1).delivered);
    b.push_back(!eval(*c, 0, 2).delivered);
    back.push_back(!eval(*c, 1, 0).delivered);
  }
  int ab = 0, aback = 0;
  for (int i = 0; i < n; ++i) {
    ab += a[i] == b[i];
    aback += a[i] == back[i];
  }
  EXPECT_NEAR(ab, n / 2.0, binomial_tol(n, 0.5));
  EXPECT_NEAR(aback, n / 2.0, binomial_tol(n, 0.5));
  EXPECT_EQ(c->link_count(), 3u);
}

TEST(ChannelStreams, SameSeedSameDrawsOtherSeedOthers) {
  auto c1 = make("bernoulli(0.5)", 1);
  auto c2 = make("bernoulli(0.5)", 1);
  auto c3 = make("bernoulli(0.5)", 2);
  const auto l1 = losses(*c1, 5, 6, 2000);
  EXPECT_EQ(l1, losses(*c2, 5, 6, 2000));
  EXPECT_NE(l1, losses(*c3, 5, 6, 2000));
  // reset() forgets link state: the streams start over.
  c1->reset(1);
  EXPECT_EQ(l1, losses(*c1, 5, 6, 2000));
}

TEST(ChannelStreams, LinkStreamDoesNotDependOnOtherLinksFirstUse) {
  auto c1 = make("bernoulli(0.5)");
  auto c2 = make("bernoulli(0.5)");
  for (int i = 0; i < 100; ++i) eval(*c2, 9, 8);  // another link first
  EXPECT_EQ(losses(*c1, 1, 2, 1000), losses(*c2, 1, 2, 1000));
}

TEST(ChannelStreams, AddingAStageLeavesOtherStagesDrawsUnchanged) {
  auto plain = make("range(2) | bernoulli(0.3)");
  auto more = make(
      "range(2) | delay(uniform, 0, 10ms) | corrupt(0.5, 2) | bernoulli(0.3) | duplicate(0.5)");
  auto lossy_first = make("range(2) | bernoulli(0.9) | bernoulli(0.3)");
  const int n = 5000;
  int second_lost = 0;
  for (int i = 0; i < n; ++i) {
    const Verdict a = eval(*plain, 2, 7);
    const Verdict b = eval(*more, 2, 7);
    ASSERT_EQ(a.delivered, b.delivered) << "packet " << i;
    // A second bernoulli has its own stream ("bernoulli.1"), the first keeps "bernoulli.0".
    const Verdict c = eval(*lossy_first, 2, 7);
    if (a.delivered) {
      second_lost += !c.delivered;
    } else {
      ASSERT_FALSE(c.delivered);
    }
  }
  EXPECT_GT(second_lost, 0);
}

TEST(ChannelStreams, DroppedPacketsStillConsumeLaterStagesDraws) {
  // The delay of packet i is the same whether or not an earlier stage lost it.
  auto lossy = make("bernoulli(0.5) | delay(uniform, 0, 10ms)");
  auto clean = make("delay(uniform, 0, 10ms)");
  int compared = 0;
  for (int i = 0; i < 2000; ++i) {
    const Verdict a = eval(*lossy, 0, 1);
    const Verdict b = eval(*clean, 0, 1);
    if (a.delivered) {
      ASSERT_EQ(a.latency, b.latency) << i;
      ++compared;
    }
  }
  EXPECT_GT(compared, 800);
}

TEST(ChannelStreams, CommonRandomNumbersNestLosses) {
  // One seed, two parameter points: every loss at p = 0.1 is also a loss at p = 0.3.
  auto lo = make("bernoulli(0.1)");
  auto hi = make("bernoulli(0.3)");
  int lo_lost = 0;
  for (int i = 0; i < 20'000; ++i) {
    const bool a = !eval(*lo, 0, 1).delivered;
    const bool b = !eval(*hi, 0, 1).delivered;
    if (a) {
      ASSERT_TRUE(b) << i;
      ++lo_lost;
    }
  }
  EXPECT_GT(lo_lost, 1000);
}

// ---------------------------------------------------------------------------
// Gilbert-Elliott

// Asymptotic variance per packet of the loss indicator of a Gilbert-Elliott
// chain: Var(L) + 2 (g_B - g_G)^2 pi_G pi_B lambda / (1 - lambda), lambda = 1 - p - r.
double gilbert_sd_of_mean(double p, double r, double h, double k, double n) {
  const double pi_b = p / (p + r);
  const double pi_g = r / (p + r);
  const double gg = 1 - k, gb = 1 - h;
  const double mean = pi_g * gg + pi_b * gb;
  const double lambda = 1 - p - r;
  const double var =
      mean * (1 - mean) + 2 * (gb - gg) * (gb - gg) * pi_g * pi_b * lambda / (1 - lambda);
  return std::sqrt(var / n);
}

TEST(ChannelGilbert, MeanLossMatchesTheory) {
  const double p = 0.05, r = 0.25, h = 0.1, k = 0.95;
  auto c = make("gilbert(0.05, 0.25, 0.1, 0.95)");
  const double theory = (1 - k) * r / (p + r) + (1 - h) * p / (p + r);
  const int n = 400'000;
  int lost = 0;
  for (int i = 0; i < n; ++i) lost += !eval(*c, 1, 2).delivered;
  EXPECT_NEAR(static_cast<double>(lost) / n, theory, 5 * gilbert_sd_of_mean(p, r, h, k, n))
      << theory;
}

TEST(ChannelGilbert, LossAndBurstFormGivesMeanLossAndBurstLength) {
  auto c = make("gilbert(loss=0.3, burst=5)");
  const double r = 0.2, p = 0.3 * r / 0.7;
  const int n = 400'000;
  int lost = 0, bursts = 0;
  bool prev = false;
  for (int i = 0; i < n; ++i) {
    const bool l = !eval(*c, 1, 2).delivered;
    lost += l;
    if (l && !prev) ++bursts;
    prev = l;
  }
  EXPECT_NEAR(static_cast<double>(lost) / n, 0.3, 5 * gilbert_sd_of_mean(p, r, 0, 1, n));
  // Bursts are geometric with mean 1/r = 5 and sd sqrt(1 - r) / r.
  const double mean_burst = static_cast<double>(lost) / bursts;
  EXPECT_NEAR(mean_burst, 5.0, 5 * std::sqrt(1 - r) / r / std::sqrt(bursts));
}

TEST(ChannelGilbert, StatePerDirectedLink) {
  // Long bursts: if two links shared a chain their losses would coincide far
  // more often than independent chains at 30 % loss each (0.09 + 0.49 = 0.58).
  auto c = make("gilbert(loss=0.3, burst=50)");
  const int n = 200'000;
  int agree = 0;
  for (int i = 0; i < n; ++i) agree += (!eval(*c, 1, 2).delivered) == (!eval(*c, 2, 1).delivered);
  const double rate = static_cast<double>(agree) / n;
  // Per link the chains are strongly correlated in time; n_eff ~ n / 100 at burst 50.
  EXPECT_NEAR(rate, 0.58, 5 * std::sqrt(0.58 * 0.42 / (n / 100.0)));
  EXPECT_LT(rate, 0.9);
}

// ---------------------------------------------------------------------------
// Log-distance

TEST(ChannelLogDistance, ReceptionProbabilityFollowsShadowing) {
  const double n_exp = 3, sigma = 4, d50 = 2;
  auto c = make("logdistance(2, 3, 4)");
  const int n = 100'000;
  for (double d : {1.0, 2.0, 3.0}) {
    int got = 0;
    for (int i = 0; i < n; ++i) got += eval(*c, 0, 1, d).delivered;
    const double p = phi(10 * n_exp * std::log10(d50 / d) / sigma);
    EXPECT_NEAR(got, p * n, binomial_tol(n, p)) << "d = " << d << " P = " << p;
  }
}

TEST(ChannelLogDistance, CutOffAndStepWithoutShadowing) {
  auto c = make("logdistance(2, 3, 4)");
  const double max = c->reach_m();
  EXPECT_NEAR(max, 2 * std::pow(10.0, 4.753424308822899 * 4 / 30.0), 1e-9);
  for (int i = 0; i < 1000; ++i) ASSERT_FALSE(eval(*c, 0, 1, max).delivered);
  auto step = make("logdistance(2, 3, 0)");
  EXPECT_DOUBLE_EQ(step->reach_m(), 2.0);
  EXPECT_TRUE(eval(*step, 0, 1, 1.999).delivered);
  EXPECT_FALSE(eval(*step, 0, 1, 2.0).delivered);
}

// ---------------------------------------------------------------------------
// Corrupt, duplicate

int flipped_bits(const Frame& a, const Frame& b) {
  int n = 0;
  for (std::size_t i = 0; i < a.size(); ++i) n += std::popcount(static_cast<unsigned>(a[i] ^ b[i]));
  return n;
}

TEST(ChannelCorrupt, FlipsExactlyBitsBits) {
  for (int bits : {1, 2, 7, 48}) {
    auto c = make("corrupt(1, " + std::to_string(bits) + ")");
    std::array<int, 48> hits{};
    for (int i = 0; i < 5000; ++i) {
      const Verdict v = eval(*c, 0, 1);
      ASSERT_TRUE(v.delivered);
      ASSERT_TRUE(v.corrupted);
      ASSERT_EQ(flipped_bits(v.bytes, kFrame), bits);
      for (int b = 0; b < 48; ++b) hits[b] += ((v.bytes[b / 8] ^ kFrame[b / 8]) >> (b % 8)) & 1;
    }
    // Every bit position gets flipped (5000 * bits / 48 expected each).
    for (int b = 0; b < 48; ++b)
      EXPECT_GT(hits[b], 0) << "bit " << b << " never flipped, bits=" << bits;
  }
}

// The radio does not read frames: corrupt flips bits of whatever length the
// frame has, and at most all of them.
TEST(ChannelCorrupt, FlipsBitsOfAFrameOfAnyLength) {
  auto c = make("corrupt(1, 3)");
  const Frame two = {0xf0, 0x0f};
  for (int i = 0; i < 200; ++i) {
    Verdict v;
    v.bytes = two;
    c->evaluate(LinkInput{0, 1, 1.0, core::Time{}}, v);
    ASSERT_TRUE(v.corrupted);
    ASSERT_EQ(v.bytes.size(), 2u);
    ASSERT_EQ(flipped_bits(v.bytes, two), 3);
  }
  auto all = make("corrupt(1, 200)");
  Verdict one;
  one.bytes = Frame{0x5a};
  all->evaluate(LinkInput{0, 1, 1.0, core::Time{}}, one);
  EXPECT_EQ(one.bytes, Frame{0xa5});  // every one of its 8 bits
  EXPECT_TRUE(one.corrupted);
  Verdict none;  // an empty frame has no bit to flip
  all->evaluate(LinkInput{0, 1, 1.0, core::Time{}}, none);
  EXPECT_TRUE(none.delivered);
  EXPECT_FALSE(none.corrupted);
  EXPECT_TRUE(none.bytes.empty());
}

TEST(ChannelCorrupt, RateMatchesP) {
  auto c = make("corrupt(0.2, 3)");
  const int n = 100'000;
  int bad = 0;
  for (int i = 0; i < n; ++i) {
    const Verdict v = eval(*c, 0, 1);
    bad += v.corrupted;
    ASSERT_EQ(flipped_bits(v.bytes, kFrame), v.corrupted ? 3 : 0);
  }
  EXPECT_NEAR(bad, 0.2 * n, binomial_tol(n, 0.2));
}

TEST(ChannelDuplicate, RateAndExtraDelay) {
  auto c = make("duplicate(0.25, 3ms)");
  const int n = 100'000;
  int dup = 0;
  for (int i = 0; i < n; ++i) {
    const Verdict v = eval(*c, 0, 1);
    if (v.duplicated) {
      ++dup;
      ASSERT_EQ(v.duplicate_extra, core::Time::ms(3));
    }
  }
  EXPECT_NEAR(dup, 0.25 * n, binomial_tol(n, 0.25));
}

// ---------------------------------------------------------------------------
// Delay

struct Moments {
  double mean = 0, sd = 0;
  std::int64_t min = INT64_MAX;
};

Moments latency_moments(std::string_view spec, int n) {
  auto c = make(spec);
  double sum = 0, sum2 = 0;
  Moments m;
  for (int i = 0; i < n; ++i) {
    const std::int64_t l = eval(*c, 0, 1).latency.count_ns();
    sum += static_cast<double>(l);
    sum2 += static_cast<double>(l) * static_cast<double>(l);
    m.min = std::min(m.min, l);
  }
  m.mean = sum / n;
  m.sd = std::sqrt(sum2 / n - m.mean * m.mean);
  return m;
}

TEST(ChannelDelay, ConstantIsExact) {
  auto c = make("delay(const, 37ms)");
  for (int i = 0; i < 100; ++i) ASSERT_EQ(eval(*c, 0, 1).latency, core::Time::ms(37));
  auto two = make("delay(const, 1ms) | delay(const, 2us)");
  EXPECT_EQ(eval(*two, 0, 1).latency, core::Time::us(1002));
  EXPECT_TRUE(two->deterministic());
}

TEST(ChannelDelay, UniformMeanAndBounds) {
  const int n = 100'000;
  const Moments m = latency_moments("delay(uniform, 2ms, 12ms)", n);
  const double sd = 10e6 / std::sqrt(12.0);
  EXPECT_NEAR(m.mean, 7e6, 5 * sd / std::sqrt(n));
  EXPECT_NEAR(m.sd, sd, 0.02 * sd);
  EXPECT_GE(m.min, 2'000'000);
}

TEST(ChannelDelay, NormalTruncatedAtZeroMean) {
  // N(1ms, 0.5ms) conditioned on >= 0: mean mu + sigma phi(a) / (1 - Phi(a)), a = -mu/sigma = -2.
  const int n = 100'000;
  const Moments m = latency_moments("delay(normal, 1ms, 500us)", n);
  const double a = -2.0;
  const double pdf = std::exp(-a * a / 2) / std::sqrt(2 * std::numbers::pi);
  const double mean = 1e6 + 0.5e6 * pdf / (1 - phi(a));
  EXPECT_NEAR(m.mean, mean, 5 * 0.5e6 / std::sqrt(n));
  EXPECT_GE(m.min, 0);
}

TEST(ChannelDelay, ExponentialMean) {
  const int n = 100'000;
  const Moments m = latency_moments("delay(exp, 2ms)", n);
  EXPECT_NEAR(m.mean, 2e6, 5 * 2e6 / std::sqrt(n));
  EXPECT_NEAR(m.sd, 2e6, 0.03 * 2e6);
  EXPECT_GE(m.min, 0);
}

TEST(ChannelDelay, StagesAdd) {
  const int n = 50'000;
  const Moments m = latency_moments("delay(const, 200ms) | delay(exp, 2ms)", n);
  EXPECT_NEAR(m.mean, 202e6, 5 * 2e6 / std::sqrt(n));
  EXPECT_GE(m.min, 200'000'000);
}

// ---------------------------------------------------------------------------
// Overflow: every time a spec can give is at most kMaxLatency, and latency sums
// saturate there, so no accepted spec overflows the 64-bit nanosecond clock.

std::string repeat_stage(std::string_view stage, int n) {
  std::string out;
  for (int i = 0; i < n; ++i) {
    if (i > 0) out += " | ";
    out += stage;
  }
  return out;
}

TEST(ChannelOverflow, TimesBeyondTheMaximumAreRefused) {
  // Each of these used to parse; summing or drawing from them overflowed.
  for (const std::string& spec :
       {std::string("delay(const, 5e9s) | delay(const, 5e9s)"),
        repeat_stage("delay(uniform, 4e9s, 4e9s)", 3), std::string("delay(exp, 9e9s)"),
        std::string("delay(normal, 9e9s, 1s)"), std::string("duplicate(0.5, 9e9s)"),
        std::string("collide(9e9s)"), std::string("delay(const, 1e18s)"),
        std::string("delay(const, 1000000000000001ns)")}) {
    try {
      parse_channel(spec);
      ADD_FAILURE() << "accepted: " << spec;
    } catch (const ChannelSpecError& e) {
      EXPECT_THAT(e.message(), HasSubstr("at most 1000000s")) << spec;
    }
  }
  EXPECT_EQ(parse_channel("delay(const, 1000000s)")->constant_latency(), kMaxLatency);
  EXPECT_EQ(kMaxLatency, core::Time::s(1'000'000));
  // The default latency the parser adds obeys the same bound.
  EXPECT_EQ(parse_channel("ideal", ChannelDefaults{2.0, kMaxLatency})->constant_latency(),
            kMaxLatency);
  EXPECT_THROW(parse_channel("ideal", ChannelDefaults{2.0, kMaxLatency + core::Time::ns(1)}),
               std::invalid_argument);
}

TEST(ChannelOverflow, StackedDelaysSaturateAtTheMaximum) {
  // Fixed delays: the channel's constant latency and its verdicts agree.
  auto fixed = make(repeat_stage("delay(const, 1000000s)", 200));
  EXPECT_TRUE(fixed->deterministic());
  EXPECT_EQ(fixed->constant_latency(), kMaxLatency);
  EXPECT_EQ(eval(*fixed, 0, 1).latency, kMaxLatency);
  auto near = make("delay(const, 999999s) | delay(const, 2s)");
  EXPECT_EQ(near->constant_latency(), kMaxLatency);
  EXPECT_EQ(make("delay(const, 999999s) | delay(const, 1s)")->constant_latency(), kMaxLatency);
  EXPECT_EQ(make("delay(const, 999998s) | delay(const, 1s)")->constant_latency(),
            kMaxLatency - core::Time::s(1));
  // Drawn delays, every kind, stacked.
  auto drawn = make(repeat_stage("delay(uniform, 999999s, 1000000s)", 50) + " | " +
                    repeat_stage("delay(normal, 1000000s, 1000000s)", 50) + " | " +
                    repeat_stage("delay(exp, 1000000s)", 50) + " | duplicate(1, 1000000s)");
  for (int i = 0; i < 100; ++i) {
    const Verdict v = eval(*drawn, 0, 1);
    ASSERT_EQ(v.latency, kMaxLatency);
    ASSERT_EQ(v.duplicate_extra, kMaxLatency);
  }
}

TEST(ChannelOverflow, HeavyTailsAreCutAtTheMaximum) {
  // Exp(10^6 s) exceeds 10^6 s with probability 1/e, N(10^6 s, 10^6 s) | >= 0
  // with 0.5 / Phi(1): those draws give exactly the maximum, the rest are as drawn.
  const int n = 20'000;
  for (const auto& [spec, p_cut] :
       {std::pair<const char*, double>{"delay(exp, 1000000s)", std::exp(-1.0)},
        std::pair<const char*, double>{"delay(normal, 1000000s, 1000000s)", 0.5 / phi(1.0)}}) {
    auto c = make(spec);
    int cut = 0;
    for (int i = 0; i < n; ++i) {
      const core::Time l = eval(*c, 0, 1).latency;
      ASSERT_GE(l, core::Time{}) << spec;
      ASSERT_LE(l, kMaxLatency) << spec;
      cut += l == kMaxLatency;
    }
    EXPECT_NEAR(cut, p_cut * n, binomial_tol(n, p_cut)) << spec;
  }
}


// ---------------------------------------------------------------------------
// Occlude (the stage alone, over a hand-made layout; tests/net/medium_test.cc
// checks it over the medium's spatial hash)

// Bodies by id; bodies_in_box returns every body with radius > 0 (a superset
// of the box, as the interface allows).
class HandLayout final : public NodeLayout {
 public:
  NodeId add(double x, double y, double r) {
    const auto id = static_cast<NodeId>(bodies_.size());
    bodies_.push_back(Body{id, x, y, r});
    return id;
  }
  Body body(NodeId id) const override { return bodies_.at(id); }
  double max_radius_m() const override {
    double m = 0;
    for (const Body& b : bodies_) m = std::max(m, b.radius_m);
    return m;
  }
  void bodies_in_box(double, double, double, double, std::vector<Body>& out) const override {
    out.clear();
    for (const Body& b : bodies_) {
      if (b.radius_m > 0) out.push_back(b);
    }
  }
  double reach_m() const override { return std::numeric_limits<double>::infinity(); }
  // The tests edit bodies_ in place: the version follows the contents.
  std::uint64_t version() const override {
    std::uint64_t h = bodies_.size();
    for (const Body& b : bodies_) {
      for (double d : {b.x_m, b.y_m, b.radius_m}) h = core::mix64(h ^ std::bit_cast<std::uint64_t>(d));
    }
    return h;
  }
  std::vector<Body> bodies_;
};

Verdict eval_in(Channel& c, const HandLayout& layout, NodeId s, NodeId r) {
  const Body a = layout.body(s);
  const Body b = layout.body(r);
  const double dx = b.x_m - a.x_m;
  const double dy = b.y_m - a.y_m;
  Verdict v;
  v.bytes = kFrame;
  c.evaluate(LinkInput{s, r, dx * dx + dy * dy, core::Time{}, &layout}, v);
  return v;
}

TEST(ChannelOcclude, ParsesWithoutParametersAndReadsTheLayout) {
  auto c = make("occlude | ideal");
  EXPECT_EQ(c->describe(), "occlude | range(2) | delay(const, 200ms)");
  EXPECT_EQ(parse_channel(c->describe())->describe(), c->describe());
  EXPECT_EQ(make("occlude() | ideal")->describe(), c->describe());
  // On its own it gets the default range in front, like any stage without reach.
  EXPECT_EQ(make("occlude")->describe(), "range(2) | occlude | delay(const, 200ms)");
  EXPECT_TRUE(c->uses_layout());
  EXPECT_FALSE(c->deterministic());  // the medium must ask per link
  EXPECT_EQ(c->reach_m(), 2.0);
  EXPECT_EQ(c->link_count(), 0u);
  EXPECT_FALSE(make("ideal")->uses_layout());
  EXPECT_FALSE(make("range(2) | bernoulli(0.1)")->uses_layout());
  EXPECT_EQ(make("range(2) | occlude | bernoulli(0.1) | delay(uniform, 0, 1ms)")->describe(),
            "range(2) | occlude | bernoulli(0.1) | delay(uniform, 0s, 1ms)");
  try {
    parse_channel("occlude(0.1) | ideal");
    ADD_FAILURE() << "occlude takes no parameters";
  } catch (const ChannelSpecError& e) {
    EXPECT_THAT(e.message(), HasSubstr("occlude: too many parameters"));
    EXPECT_EQ(e.column(), 9u);
  }
}

TEST(ChannelOcclude, BlockerOnTheLineBlocksOffTheLineDoesNot) {
  auto c = make("occlude | ideal");
  HandLayout l;
  const NodeId s = l.add(0, 0, 0.085);
  const NodeId r = l.add(1.5, 0, 0.085);
  const NodeId on = l.add(0.75, 0, 0.085);
  Verdict v = eval_in(*c, l, s, r);
  EXPECT_FALSE(v.delivered);
  EXPECT_EQ(v.cause, 0);  // the occlude stage
  EXPECT_TRUE(eval_in(*c, l, s, on).delivered);  // the blocker itself hears the sender
  EXPECT_FALSE(eval_in(*c, l, r, s).delivered);  // both directions
  l.bodies_[on].y_m = 0.085 + 0.001;             // off the line by more than its radius
  EXPECT_TRUE(eval_in(*c, l, s, r).delivered);
  l.bodies_[on].y_m = -0.084;  // within its radius, below the line
  EXPECT_FALSE(eval_in(*c, l, s, r).delivered);
  // A diagonal link: the blocker's centre on the segment.
  l.bodies_[r] = Body{r, 1.0, 1.0, 0.085};
  l.bodies_[on] = Body{on, 0.3, 0.3, 0.085};
  EXPECT_FALSE(eval_in(*c, l, s, r).delivered);
  l.bodies_[on] = Body{on, 0.3 + 0.1, 0.3 - 0.1, 0.085};  // 0.141 m off the diagonal
  EXPECT_TRUE(eval_in(*c, l, s, r).delivered);
}

TEST(ChannelOcclude, BodiesBehindEitherEndDoNotBlock) {
  auto c = make("occlude | ideal");
  HandLayout l;
  const NodeId s = l.add(0, 0, 0.085);
  const NodeId r = l.add(1, 0, 0.085);
  const NodeId behind_r = l.add(1.2, 0, 0.085);
  const NodeId behind_s = l.add(-0.2, 0, 0.085);
  EXPECT_TRUE(eval_in(*c, l, s, r).delivered);
  EXPECT_TRUE(eval_in(*c, l, r, s).delivered);
  // But the bodies in front of them block their own links.
  EXPECT_FALSE(eval_in(*c, l, s, behind_r).delivered);  // r is in the way
  EXPECT_FALSE(eval_in(*c, l, r, behind_s).delivered);  // s is in the way
  EXPECT_TRUE(eval_in(*c, l, behind_s, s).delivered);   // adjacent: nothing between
}

// Ties: touching the segment does not block, nor does a closest point exactly
// at an end. Dyadic coordinates keep the arithmetic exact.
TEST(ChannelOcclude, TiesDoNotBlock) {
  auto c = make("occlude | ideal");
  HandLayout l;
  const NodeId s = l.add(0, 0, 0.0);
  const NodeId r = l.add(1, 0, 0.0);
  const NodeId b = l.add(0.5, 0.125, 0.125);  // touches the segment at (0.5, 0)
  EXPECT_TRUE(eval_in(*c, l, s, r).delivered);
  l.bodies_[b].radius_m = std::nextafter(0.125, 1.0);  // overlaps it by an ulp
  EXPECT_FALSE(eval_in(*c, l, s, r).delivered);
  l.bodies_[b].y_m = std::nextafter(0.125, 0.0);  // back to the original radius, moved in
  l.bodies_[b].radius_m = 0.125;
  EXPECT_FALSE(eval_in(*c, l, s, r).delivered);
  // Beside the sender and beside the receiver: the closest point is an end.
  l.bodies_[b] = Body{b, 0.0, 0.0625, 0.125};
  EXPECT_TRUE(eval_in(*c, l, s, r).delivered);
  l.bodies_[b] = Body{b, 1.0, -0.0625, 0.125};
  EXPECT_TRUE(eval_in(*c, l, s, r).delivered);
  l.bodies_[b] = Body{b, 0.0078125, 0.0625, 0.125};  // just inside the ends
  EXPECT_FALSE(eval_in(*c, l, s, r).delivered);
  l.bodies_[b] = Body{b, 1.0 - 0.0078125, 0.0625, 0.125};
  EXPECT_FALSE(eval_in(*c, l, s, r).delivered);
}

TEST(ChannelOcclude, RadiusZeroAndNoLayoutBlockNothing) {
  auto c = make("occlude | ideal");
  HandLayout l;
  const NodeId s = l.add(0, 0, 0.0);
  const NodeId r = l.add(1.5, 0, 0.0);
  const NodeId on = l.add(0.75, 0, 0.0);
  EXPECT_TRUE(eval_in(*c, l, s, r).delivered);  // every radius 0
  l.bodies_[s].radius_m = l.bodies_[r].radius_m = 0.3;
  EXPECT_TRUE(eval_in(*c, l, s, r).delivered);  // the ends' bodies never block
  l.bodies_[on].radius_m = 0.01;
  EXPECT_FALSE(eval_in(*c, l, s, r).delivered);
  // Without a layout (one link on its own, as `waggle channel sample` runs it).
  EXPECT_TRUE(eval(*c, s, r, 1.5).delivered);
  // Sender and receiver at one point: no segment, nothing between.
  l.bodies_[r].x_m = 0;
  EXPECT_TRUE(eval_in(*c, l, s, r).delivered);
}

TEST(ChannelOcclude, CountsAgainstTheFirstStageThatDrops) {
  HandLayout l;
  const NodeId s = l.add(0, 0, 0.085);
  const NodeId far = l.add(3, 0, 0.085);
  const NodeId r = l.add(1.5, 0, 0.085);
  l.add(0.75, 0, 0.085);
  auto first = make("occlude | range(2)");
  auto after = make("range(2) | occlude");
  EXPECT_EQ(eval_in(*first, l, s, r).cause, 0);
  EXPECT_EQ(eval_in(*after, l, s, r).cause, 1);
  // A link out of range that is also blocked counts where the pipeline drops it first.
  EXPECT_EQ(eval_in(*first, l, s, far).cause, 0);
  EXPECT_EQ(eval_in(*after, l, s, far).cause, 0);
}

TEST(ChannelOcclude, DrawsNothingSoOtherStagesKeepTheirStreams) {
  HandLayout l;
  const NodeId s = l.add(0, 0, 0.085);
  const NodeId open = l.add(0, 1.5, 0.085);
  const NodeId shadowed = l.add(1.5, 0, 0.085);
  l.add(0.75, 0, 0.085);
  auto plain = make("range(2) | bernoulli(0.3) | delay(uniform, 0, 10ms)");
  auto occl = make("range(2) | occlude | bernoulli(0.3) | delay(uniform, 0, 10ms)");
  auto occl_late = make("range(2) | bernoulli(0.3) | delay(uniform, 0, 10ms) | occlude");
  int lost = 0;
  for (int i = 0; i < 3000; ++i) {
    const Verdict a = eval_in(*plain, l, s, open);
    const Verdict b = eval_in(*occl, l, s, open);
    const Verdict c = eval_in(*occl_late, l, s, open);
    ASSERT_EQ(a.delivered, b.delivered) << i;
    ASSERT_EQ(a.delivered, c.delivered) << i;
    ASSERT_EQ(a.latency, b.latency) << i;
    lost += !a.delivered;
    // The shadowed link is always lost, and its other stages still draw: its
    // plain twin's draws are consumed alike, so the streams stay in step.
    const Verdict sa = eval_in(*plain, l, s, shadowed);
    const Verdict sb = eval_in(*occl, l, s, shadowed);
    ASSERT_FALSE(sb.delivered);
    ASSERT_EQ(sb.cause, 1);  // occlude, before bernoulli in `occl`
    ASSERT_EQ(sb.latency, sa.latency) << i;
  }
  EXPECT_NEAR(lost, 900, binomial_tol(3000, 0.3));
  // The stage keeps no per-link state: only the stochastic stages' links exist.
  EXPECT_EQ(occl->link_count(), plain->link_count());
}

TEST(ChannelOcclude, KnownStagesSaysSampleDoesNotApplyIt) {
  bool found = false;
  for (const StageInfo& s : known_stages()) {
    if (s.name == "occlude") {
      found = true;
      EXPECT_THAT(std::string(s.synopsis), HasSubstr("not applied by channel sample"));
    }
  }
  EXPECT_TRUE(found);
}

}  // namespace
}  // namespace waggle::net
