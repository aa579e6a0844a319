#include "analysis/ratios.h"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>

#include "experiment/output.h"

namespace waggle::analysis {

using experiment::ConditionStats;
using experiment::fixed;

namespace {
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
}  // namespace

const ConditionStats* find_condition(const std::vector<ConditionStats>& stats, const std::string& name) {
  for (const auto& c : stats) {
    if (c.name == name) return &c;
  }
  return nullptr;
}

std::vector<const ConditionStats*> utility_sets(const std::vector<ConditionStats>& stats) {
  std::vector<const ConditionStats*> out;
  for (int k = 1; k <= 9; ++k) {
    if (const ConditionStats* c = find_condition(stats, "set" + std::to_string(k))) out.push_back(c);
  }
  return out;
}

std::string ratio_text(const Ratio& r) {
  if (std::isnan(r.value)) return "NaN";
  // Two decimals, or two significant digits for a ratio below 0.1 (so that
  // 0.0031 does not read as 0.00).
  const double a = std::fabs(r.value);
  const int digits = a > 0.0 && a < 0.1 ? 1 - static_cast<int>(std::floor(std::log10(a))) : 2;
  if (std::isnan(r.ci_low) || std::isnan(r.ci_high)) return fixed(r.value, digits);  // no interval
  return fixed(r.value, digits) + " [" + fixed(r.ci_low, digits) + ", " + fixed(r.ci_high, digits) + "]";
}

const std::vector<PaperRow>& paper_table3() {
  static const std::vector<PaperRow> rows = {
      {"set1", 995.88, 1469.956, 0.6775}, {"set2", 991.26, 1469.595, 0.6745}, {"set3", 972.54, 1470.362, 0.6614},
      {"set4", 975.94, 1485.119, 0.6571}, {"set5", 989.76, 1468.137, 0.6742}, {"set6", 1002, 1447.042, 0.6924},
      {"set7", 979.82, 1453.959, 0.6739}, {"set8", 989.7, 1475.9, 0.6706},    {"set9", 995.22, 1502.555, 0.6624},
      {"rcs", 637.44, 3554.704, 0.1793},  {"crw", 373.52, 0, kNaN},
  };
  return rows;
}

const PaperRow* paper_row(const std::string& condition) {
  for (const PaperRow& r : paper_table3()) {
    if (condition == r.condition) return &r;
  }
  return nullptr;
}

Ratio ratio_of_means(const core::Summary& a, const core::Summary& b) {
  Ratio r;
  if (a.n == 0 || b.n == 0 || b.mean == 0.0) {
    r.value = r.ci_low = r.ci_high = kNaN;
    return r;
  }
  r.value = a.mean / b.mean;
  if (a.n < 2 || b.n < 2) {
    r.ci_low = r.ci_high = kNaN;
    return r;
  }
  // Delta method: var(A/B) ~ (A/B)^2 (var A / A^2 + var B / B^2), the variances
  // being those of the means. The critical value is Student's t at the
  // Welch-Satterthwaite degrees of freedom of the two relative variances
  // (rounded down), as for a difference of two means with unequal variances.
  const double va = a.mean != 0.0 ? (a.sd * a.sd / static_cast<double>(a.n)) / (a.mean * a.mean) : 0.0;
  const double vb = (b.sd * b.sd / static_cast<double>(b.n)) / (b.mean * b.mean);
  const double se = std::fabs(r.value) * std::sqrt(va + vb);
  if (!(se > 0.0)) {
    r.ci_low = r.ci_high = se == 0.0 ? r.value : kNaN;
    return r;
  }
  const double dof = (va + vb) * (va + vb) /
                     (va * va / static_cast<double>(a.n - 1) + vb * vb / static_cast<double>(b.n - 1));
  const double t = core::student_t_critical(0.95, static_cast<std::size_t>(std::max(1.0, std::floor(dof))));
  r.ci_low = r.value - t * se;
  r.ci_high = r.value + t * se;
  return r;
}

}  // namespace waggle::analysis
