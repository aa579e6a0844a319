#include "core/stats.h"

#include <cmath>
#include <limits>

#include <boost/math/distributions/students_t.hpp>

namespace waggle::core {

double student_t_critical(double confidence, std::size_t dof) {
  const boost::math::students_t dist(static_cast<double>(dof));
  return boost::math::quantile(dist, 0.5 + confidence / 2.0);
}

Summary summarize(std::span<const double> values, double confidence) {
  constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
  Summary s;
  // Two passes (mean, then squared deviations) for numerical stability.
  double sum = 0.0;
  for (double v : values) {
    if (std::isnan(v)) {
      ++s.n_nan;
      continue;
    }
    sum += v;
    ++s.n;
  }
  if (s.n == 0) {
    s.mean = s.sd = s.ci_low = s.ci_high = s.half_width = kNaN;
    return s;
  }
  s.mean = sum / static_cast<double>(s.n);
  if (s.n < 2) {
    s.sd = s.ci_low = s.ci_high = s.half_width = kNaN;
    return s;
  }
  double ss = 0.0;
  for (double v : values) {
    if (std::isnan(v)) continue;
    ss += (v - s.mean) * (v - s.mean);
  }
  s.sd = std::sqrt(ss / static_cast<double>(s.n - 1));
  s.half_width = student_t_critical(confidence, s.n - 1) * s.sd / std::sqrt(static_cast<double>(s.n));
  s.ci_low = s.mean - s.half_width;
  s.ci_high = s.mean + s.half_width;
  return s;
}

}  // namespace waggle::core
