// logdistance: log-distance path loss with log-normal shadowing.

#include "core/fmath.h"
#include "net/stages/stage_kit.h"

namespace waggle::net {
namespace {

// Phi^-1(1e-6): where the default logdistance cut-off sits.
constexpr double kLogDistanceCutoffZ = 4.753424308822899;

class LogDistanceStage final : public RandomStage {
 public:
  LogDistanceStage(double d50_m, double exponent, double sigma_db, double max_m)
      : d50_m_(d50_m), n_(exponent), sigma_db_(sigma_db), max_m_(max_m), max_sq_(max_m * max_m) {}
  static double default_max_m(double d50_m, double exponent, double sigma_db) {
    return d50_m * core::fm::pow(10.0, kLogDistanceCutoffZ * sigma_db / (10.0 * exponent));
  }
  std::string_view name() const override { return "logdistance"; }
  std::string describe() const override {
    return "logdistance(" + core::format_number(d50_m_) + ", " + core::format_number(n_) + ", " +
           core::format_number(sigma_db_) + ", " + core::format_number(max_m_) + ")";
  }
  double reach_m() const override { return max_m_; }
  bool stateful() const override { return sigma_db_ > 0.0; }
  void apply(const LinkInput& in, std::size_t link, std::uint8_t self, Verdict& v) override {
    const double shadow_db = sigma_db_ > 0.0 ? rngs_[link].normal(0.0, sigma_db_) : 0.0;
    if (!(in.distance_sq_m2 < max_sq_)) {
      drop(v, self);
      return;
    }
    // Margin of the mean received power over the threshold, in dB:
    // 10 n log10(d50 / d) = 5 n log10(d50^2 / d^2).
    const double margin_db = 5.0 * n_ * core::fm::log10(d50_m_ * d50_m_ / in.distance_sq_m2);
    if (!(shadow_db < margin_db)) drop(v, self);
  }

 private:
  double d50_m_, n_, sigma_db_, max_m_, max_sq_;
};

std::unique_ptr<Stage> make_logdistance(StageArgs& a) {
  const double d50 =
      a.real(0, "d50", std::nullopt, {0.0, kInf, true, true}, "m", "median range in m");
  const double n = a.real(1, "n", 3.0, {0.0, kInf, true, true}, "", "path-loss exponent");
  const double sigma = a.real(2, "sigma", 4.0, {0.0, kInf, false, true}, "dB", "shadowing in dB");
  const double max = a.real(3, "max", LogDistanceStage::default_max_m(d50, n, sigma),
                            {0.0, kInf, true, true}, "m", "cut-off in m");
  if (!std::isfinite(max)) {  // only the default can be: a given max must be finite
    a.fail_stage("logdistance: sigma / n is too large for a finite default cut-off; give max");
  }
  return std::make_unique<LogDistanceStage>(d50, n, sigma, max);
}

}  // namespace

extern const StageEntry kStage_logdistance{
    "logdistance",
    "logdistance(d50, n=3, sigma=4dB, max): log-distance path loss, log-normal shadowing",
    "logdistance(1.5, 3, 4dB, 2)", make_logdistance};

}  // namespace waggle::net
