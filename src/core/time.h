#pragma once
// Simulated time: a signed 64-bit count of nanoseconds since the start of a run.
// Integer time keeps event ordering exact; no floating point ever orders events.

#include <cstdint>
#include <compare>
#include <string>

namespace waggle::core {

class Time {
 public:
  constexpr Time() = default;

  static constexpr Time ns(std::int64_t n) { return Time(n); }
  static constexpr Time us(std::int64_t n) { return Time(n * 1'000); }
  static constexpr Time ms(std::int64_t n) { return Time(n * 1'000'000); }
  static constexpr Time s(std::int64_t n) { return Time(n * 1'000'000'000); }
  // Seconds given as a double, rounded to the nearest nanosecond.
  static Time from_seconds(double seconds);
  // `n` ticks of length `tick`.
  static constexpr Time ticks(std::int64_t n, Time tick) { return Time(n * tick.ns_); }
  static constexpr Time max() { return Time(INT64_MAX); }

  constexpr std::int64_t count_ns() const { return ns_; }
  constexpr double seconds() const { return static_cast<double>(ns_) * 1e-9; }
  // Whole ticks of length `tick` elapsed at this time (floor). REQUIRES: tick > 0.
  constexpr std::int64_t whole_ticks(Time tick) const {
    const std::int64_t q = ns_ / tick.ns_;
    return (ns_ % tick.ns_ != 0 && ns_ < 0) ? q - 1 : q;
  }

  constexpr auto operator<=>(const Time&) const = default;
  constexpr Time operator+(Time o) const { return Time(ns_ + o.ns_); }
  constexpr Time operator-(Time o) const { return Time(ns_ - o.ns_); }
  constexpr Time& operator+=(Time o) { ns_ += o.ns_; return *this; }
  constexpr Time& operator-=(Time o) { ns_ -= o.ns_; return *this; }
  constexpr Time operator*(std::int64_t k) const { return Time(ns_ * k); }

  // Human-readable, exact: "0s", "200ms", "1.5s", "12ns", "-3us".
  std::string to_string() const;

 private:
  constexpr explicit Time(std::int64_t n) : ns_(n) {}
  std::int64_t ns_ = 0;
};

}  // namespace waggle::core
