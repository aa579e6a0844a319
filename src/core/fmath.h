// The transcendental functions the model calls (motion, target choice, the
// exponential and normal draws, path loss, decay, block weights), from one
// place, so a run's results can be made independent of the C library.
//
// Two implementations sit behind one set of names:
//   - libm (run.math = libm; the model's math before run.math existed, kept
//     so results made with it can be reproduced): std::exp, std::sin, ... as
//     the C library provides them. glibc picks among builds of these at load time by CPU
//     (with and without fused multiply-add), and the builds differ in the last
//     bit on some inputs, so a run's results can differ between machines, and
//     between C libraries.
//   - portable (the default, run.math = portable): fm::portable below. Each function is
//     built from IEEE-754 basic operations only (+ - * / sqrt, exact scaling
//     by powers of two, exact fmod) in a fixed order, with constants written
//     out bit for bit, so it returns the same bits on every IEEE-754 machine
//     and C library, given a build without fused multiply-add contraction
//     (the project compiles with -ffp-contract=off).
//
// Accuracy of portable, measured against glibc (tests/core/fmath_test.cc):
// exp, log, sin, cos, atan2, hypot within 2 ulps; log10 within 3; pow within
// 2 for integer exponents (computed in double-double) and, for others
// (exp(y log x)), within 64 while |y log x| <= 30 (the model's uses), the
// error growing with |y log x| beyond. sin and cos reduce exactly for |x| < 1.6e6 (2^20
// quarter turns); beyond that they reduce modulo the double nearest 2 pi first,
// which is deterministic but not accurate (no model argument comes near).
//
// The mode is per thread: run_once sets it for its run (ModeScope), and
// core::WorkerPool hands the caller's mode to its threads, so runs of either
// mode can go side by side in one process.
#pragma once

#include <cmath>
#include <cstdint>

namespace waggle::core::fm {

enum class Mode : std::uint8_t { kLibm, kPortable };

namespace portable {
double exp(double x);
double log(double x);
double log10(double x);
double pow(double x, double y);
double sin(double x);
double cos(double x);
double atan2(double y, double x);
double hypot(double x, double y);
}  // namespace portable

namespace detail {
inline thread_local Mode mode = Mode::kPortable;
}

inline Mode mode() { return detail::mode; }

// Sets this thread's mode for its lifetime, then restores the one before.
class ModeScope {
 public:
  explicit ModeScope(Mode m) : saved_(detail::mode) { detail::mode = m; }
  ~ModeScope() { detail::mode = saved_; }
  ModeScope(const ModeScope&) = delete;
  ModeScope& operator=(const ModeScope&) = delete;

 private:
  Mode saved_;
};

inline bool is_portable() { return detail::mode == Mode::kPortable; }

inline double exp(double x) { return is_portable() ? portable::exp(x) : std::exp(x); }
inline double log(double x) { return is_portable() ? portable::log(x) : std::log(x); }
inline double log10(double x) { return is_portable() ? portable::log10(x) : std::log10(x); }
inline double pow(double x, double y) { return is_portable() ? portable::pow(x, y) : std::pow(x, y); }
inline double sin(double x) { return is_portable() ? portable::sin(x) : std::sin(x); }
inline double cos(double x) { return is_portable() ? portable::cos(x) : std::cos(x); }
inline double atan2(double y, double x) { return is_portable() ? portable::atan2(y, x) : std::atan2(y, x); }
inline double hypot(double x, double y) { return is_portable() ? portable::hypot(x, y) : std::hypot(x, y); }

}  // namespace waggle::core::fm
