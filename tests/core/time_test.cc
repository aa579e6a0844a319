#include "core/time.h"

#include <gtest/gtest.h>

namespace waggle::core {
namespace {

TEST(Time, UnitsAreExactNanoseconds) {
  EXPECT_EQ(Time::ns(7).count_ns(), 7);
  EXPECT_EQ(Time::us(3).count_ns(), 3'000);
  EXPECT_EQ(Time::ms(200).count_ns(), 200'000'000);
  EXPECT_EQ(Time::s(2).count_ns(), 2'000'000'000);
  EXPECT_EQ(Time::ticks(5, Time::ms(200)), Time::s(1));
  EXPECT_EQ(Time::from_seconds(0.2), Time::ms(200));
  EXPECT_EQ(Time::from_seconds(1e-9), Time::ns(1));
}

TEST(Time, WholeTicksFloors) {
  const Time tick = Time::ms(200);
  EXPECT_EQ(Time::ms(0).whole_ticks(tick), 0);
  EXPECT_EQ(Time::ms(199).whole_ticks(tick), 0);
  EXPECT_EQ(Time::ms(200).whole_ticks(tick), 1);
  EXPECT_EQ(Time::ms(-1).whole_ticks(tick), -1);
}

TEST(Time, ArithmeticAndOrder) {
  Time t = Time::ms(200);
  t += Time::ms(50);
  EXPECT_EQ(t, Time::ms(250));
  EXPECT_LT(Time::ms(1), Time::ms(2));
  EXPECT_EQ(Time::ms(3) - Time::ms(1), Time::ms(2));
  EXPECT_EQ(Time::ms(3) * 4, Time::ms(12));
}

TEST(Time, PrintsExactly) {
  EXPECT_EQ(Time().to_string(), "0s");
  EXPECT_EQ(Time::ms(200).to_string(), "200ms");
  EXPECT_EQ(Time::ms(1500).to_string(), "1.5s");
  EXPECT_EQ(Time::ns(12).to_string(), "12ns");
  EXPECT_EQ(Time::us(-3).to_string(), "-3us");
  EXPECT_EQ(Time::ns(1'000'000'001).to_string(), "1.000000001s");
}

}  // namespace
}  // namespace waggle::core
