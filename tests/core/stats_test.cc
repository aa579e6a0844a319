#include "core/stats.h"

#include <cmath>
#include <limits>
#include <vector>

#include <gtest/gtest.h>

namespace waggle::core {
namespace {

TEST(Stats, StudentTCriticalMatchesTables) {
  EXPECT_NEAR(student_t_critical(0.95, 1), 12.706, 1e-3);
  EXPECT_NEAR(student_t_critical(0.95, 9), 2.262, 1e-3);
  EXPECT_NEAR(student_t_critical(0.95, 49), 2.0096, 1e-4);
  EXPECT_NEAR(student_t_critical(0.99, 30), 2.750, 1e-3);
}

TEST(Stats, SummaryByHand) {
  // mean 5, sample variance ((9+1+1+9)/3) = 20/3.
  const std::vector<double> v{2, 4, 6, 8};
  const Summary s = summarize(v);
  EXPECT_EQ(s.n, 4u);
  EXPECT_DOUBLE_EQ(s.mean, 5.0);
  EXPECT_NEAR(s.sd, std::sqrt(20.0 / 3.0), 1e-12);
  const double hw = 3.182446305 * std::sqrt(20.0 / 3.0) / 2.0;
  EXPECT_NEAR(s.half_width, hw, 1e-6);
  EXPECT_NEAR(s.ci_low, 5.0 - hw, 1e-6);
  EXPECT_NEAR(s.ci_high, 5.0 + hw, 1e-6);
}

TEST(Stats, NaNsAreCountedAndExcluded) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const std::vector<double> v{1, nan, 3};
  const Summary s = summarize(v);
  EXPECT_EQ(s.n, 2u);
  EXPECT_EQ(s.n_nan, 1u);
  EXPECT_DOUBLE_EQ(s.mean, 2.0);
  const Summary all_nan = summarize(std::vector<double>{nan, nan});
  EXPECT_EQ(all_nan.n, 0u);
  EXPECT_TRUE(std::isnan(all_nan.mean));
  const Summary one = summarize(std::vector<double>{4});
  EXPECT_DOUBLE_EQ(one.mean, 4.0);
  EXPECT_TRUE(std::isnan(one.sd));
}

}  // namespace
}  // namespace waggle::core
