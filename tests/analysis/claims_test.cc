// The paper's claim checks (analysis/claims.h): each verdict on made-up
// statistics whose intervals sit above, below or across a claim's bound.

#include <cmath>
#include <string>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "analysis/claims.h"

namespace waggle::analysis {

using experiment::ConditionStats;
namespace {

using ::testing::HasSubstr;

// The delta-method interval of a ratio of means, worked by hand: A = 10 (sd 1,
// n 10), B = 5 (sd 1, n 10). Relative variances of the means 0.001 and 0.004,
// se = 2 sqrt(0.005); Welch-Satterthwaite dof = 0.005^2 / ((0.001^2 + 0.004^2)
// / 9) = 13.2, so t_{0.975, 13} = 2.160369.
TEST(RatioOfMeans, DeltaMethodWithWelchDegreesOfFreedom) {
  core::Summary a, b;
  a.n = b.n = 10;
  a.mean = 10;
  b.mean = 5;
  a.sd = b.sd = 1;
  const Ratio r = ratio_of_means(a, b);
  EXPECT_DOUBLE_EQ(r.value, 2.0);
  const double half = 2.160369 * 2.0 * std::sqrt(0.005);
  EXPECT_NEAR(r.ci_low, 2.0 - half, 1e-6);
  EXPECT_NEAR(r.ci_high, 2.0 + half, 1e-6);
  b.sd = a.sd = 0;
  const Ratio exact = ratio_of_means(a, b);
  EXPECT_EQ(exact.ci_low, 2.0) << "no spread: the interval is the value";
  EXPECT_EQ(exact.ci_high, 2.0);
}

// A condition of 50 runs with the given means and sds of B, I and P.
ConditionStats condition(const std::string& name, double b, double b_sd, double i, double i_sd, double p,
                         double p_sd) {
  ConditionStats c;
  c.name = name;
  c.runs = 50;
  auto fill = [](core::Summary& s, double mean, double sd) {
    s.n = 50;
    s.mean = mean;
    s.sd = sd;
    s.half_width = 2.0 * sd / 7.07;
    s.ci_low = mean - s.half_width;
    s.ci_high = mean + s.half_width;
  };
  fill(c.blocks, b, b_sd);
  fill(c.inaccuracies, i, i_sd);
  fill(c.performance, p, p_sd);
  return c;
}

const ClaimCheck& claim(const std::vector<ClaimCheck>& checks, const std::string& key) {
  for (const ClaimCheck& c : checks) {
    if (c.key == key) return c;
  }
  throw std::runtime_error("no claim " + key);
}

// Nine sets, RCS and CRW as in the paper's Table 3 (narrow intervals).
std::vector<ConditionStats> like_the_paper() {
  std::vector<ConditionStats> s;
  for (int k = 1; k <= 9; ++k) s.push_back(condition("set" + std::to_string(k), 990 + k, 20, 1470, 30, 0.67, 0.02));
  s.push_back(condition("rcs", 637, 20, 3555, 60, 0.18, 0.01));
  s.push_back(condition("crw", 374, 15, 0, 0, 0, 0));
  return s;
}

TEST(Claims, AllHoldOnStatisticsLikeThePapers) {
  const auto checks = check_claims(like_the_paper());
  ASSERT_EQ(checks.size(), 5u);
  for (const ClaimCheck& c : checks) EXPECT_EQ(c.verdict, ClaimVerdict::kHolds) << c.key << ": " << c.evidence;
  EXPECT_EQ(claim(checks, "utility_b").sets_hold, 9u);
  EXPECT_THAT(claim(checks, "rcs_crw").evidence, HasSubstr("1.70 ["));
}

TEST(Claims, PapersOwnTableHoldsEveryClaim) {
  for (const ClaimCheck& c : paper_claims()) EXPECT_EQ(c.verdict, ClaimVerdict::kHolds) << c.key;
  EXPECT_THAT(claim(paper_claims(), "sets_alike").evidence, HasSubstr("set6 / set3 1.03"));
}

TEST(Claims, FailsWhenIntervalsAreWhollyOnTheOtherSide) {
  auto s = like_the_paper();
  for (int k = 0; k < 9; ++k) s[k] = condition(s[k].name, 100 + 3 * k, 10, 400000, 10000, 0.0003, 0.00002);
  s[10] = condition("crw", 2000, 20, 0, 0, 0, 0);
  const auto checks = check_claims(s);
  EXPECT_EQ(claim(checks, "utility_b").verdict, ClaimVerdict::kFails);
  EXPECT_EQ(claim(checks, "utility_b").sets_fail, 9u);
  EXPECT_EQ(claim(checks, "rcs_i").verdict, ClaimVerdict::kFails);
  EXPECT_EQ(claim(checks, "utility_p").verdict, ClaimVerdict::kFails);
  EXPECT_EQ(claim(checks, "rcs_crw").verdict, ClaimVerdict::kFails);
  // 124 / 100 with intervals of a few per cent: wholly above 1.1.
  EXPECT_EQ(claim(checks, "sets_alike").verdict, ClaimVerdict::kFails);
  EXPECT_THAT(claim(checks, "sets_alike").evidence, HasSubstr("set9 / set1"));
}

TEST(Claims, UndecidedWhenAnIntervalStraddlesTheBound) {
  auto s = like_the_paper();
  // I RCS / I utility = 2 exactly at the means, with wide intervals.
  for (int k = 0; k < 9; ++k) s[k].inaccuracies = condition("x", 0, 0, 1777, 400, 0, 0).inaccuracies;
  // B RCS / B CRW = 1, wide.
  s[10] = condition("crw", 637, 100, 0, 0, 0, 0);
  const auto checks = check_claims(s);
  EXPECT_EQ(claim(checks, "rcs_i").verdict, ClaimVerdict::kUndecided);
  EXPECT_EQ(claim(checks, "rcs_i").sets_hold + claim(checks, "rcs_i").sets_fail, 0u);
  EXPECT_EQ(claim(checks, "rcs_crw").verdict, ClaimVerdict::kUndecided);
  EXPECT_EQ(claim(checks, "utility_b").verdict, ClaimVerdict::kHolds);
}

TEST(Claims, MixedWhenSomeSetsHoldAndOthersFail) {
  auto s = like_the_paper();
  s[2] = condition("set3", 300, 10, 1470, 30, 0.2, 0.01);  // below RCS in B, at RCS in P
  const auto checks = check_claims(s);
  const ClaimCheck& b = claim(checks, "utility_b");
  EXPECT_EQ(b.verdict, ClaimVerdict::kMixed);
  EXPECT_EQ(b.sets_hold, 8u);
  EXPECT_EQ(b.sets_fail, 1u);
  EXPECT_THAT(b.evidence, HasSubstr("from set3 0.47 ["));
}

TEST(Claims, MissingConditionsAreNotTested) {
  std::vector<ConditionStats> s = {condition("set1", 100, 10, 100, 10, 1, 0.1), condition("crw", 50, 5, 0, 0, 0, 0)};
  const auto checks = check_claims(s);
  EXPECT_EQ(claim(checks, "utility_b").verdict, ClaimVerdict::kNotTested);
  EXPECT_EQ(claim(checks, "rcs_crw").verdict, ClaimVerdict::kNotTested);
  EXPECT_EQ(claim(checks, "sets_alike").verdict, ClaimVerdict::kNotTested);  // one set only
}

TEST(Claims, MatrixHasThePapersRowAndOneRowPerReading) {
  auto bad = like_the_paper();
  for (int k = 0; k < 9; ++k) bad[k].blocks = condition("x", 100, 10, 0, 0, 0, 0).blocks;
  const std::string md = claims_matrix_markdown({{"good", "r/good", like_the_paper()}, {"bad", "r/bad", bad}},
                                                "waggle claims r/good r/bad");
  EXPECT_EQ(md.rfind(kClaimsTitle, 0), 0u);
  EXPECT_THAT(md, HasSubstr("| paper (Table 3) | 50 per condition | holds (9/9) | holds (9/9) | holds (9/9) | holds | "
                            "holds |"));
  EXPECT_THAT(md, HasSubstr("| good | 50 per condition | holds (9/9) |"));
  EXPECT_THAT(md, HasSubstr("| bad | 50 per condition | fails (0/9) |"));
  EXPECT_THAT(md, HasSubstr("### bad (`r/bad`)"));
  EXPECT_THAT(md, HasSubstr("Made by `waggle claims r/good r/bad`"));
}

}  // namespace
}  // namespace waggle::analysis
