#pragma once
// Summary statistics over replications: mean, sample standard deviation and a
// Student-t confidence interval for the mean (Boost.Math quantiles).

#include <cstddef>
#include <span>

namespace waggle::core {

struct Summary {
  std::size_t n = 0;       // number of finite values summarised
  std::size_t n_nan = 0;   // values that were NaN (e.g. P when I = 0), excluded
  double mean = 0.0;       // NaN when n == 0
  double sd = 0.0;         // sample sd (n - 1); NaN when n < 2
  double ci_low = 0.0;     // mean -/+ t_{1-a/2, n-1} sd / sqrt(n); NaN when n < 2
  double ci_high = 0.0;
  double half_width = 0.0;
};

// REQUIRES: 0 < confidence < 1. Non-finite values other than NaN count as values.
Summary summarize(std::span<const double> values, double confidence = 0.95);

// Two-sided Student t quantile t_{1 - alpha/2, dof}. REQUIRES: dof >= 1.
double student_t_critical(double confidence, std::size_t dof);

}  // namespace waggle::core
