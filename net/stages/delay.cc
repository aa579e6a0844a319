// delay: constant or drawn latency.

#include "net/stages/stage_kit.h"

namespace waggle::net {
namespace {

enum class DelayKind { kConst, kUniform, kNormal, kExp };

class DelayStage final : public RandomStage {
 public:
  DelayStage(DelayKind kind, core::Time a, core::Time b) : kind_(kind), a_(a), b_(b) {}
  std::string_view name() const override { return "delay"; }
  std::string describe() const override {
    switch (kind_) {
      case DelayKind::kConst:
        return "delay(const, " + fmt_time(a_) + ")";
      case DelayKind::kUniform:
        return "delay(uniform, " + fmt_time(a_) + ", " + fmt_time(b_) + ")";
      case DelayKind::kNormal:
        return "delay(normal, " + fmt_time(a_) + ", " + fmt_time(b_) + ")";
      case DelayKind::kExp:
        return "delay(exp, " + fmt_time(a_) + ")";
    }
    return "delay()";
  }
  bool stateful() const override { return kind_ != DelayKind::kConst; }
  bool fixed() const override { return kind_ == DelayKind::kConst; }
  core::Time fixed_latency() const override {
    return kind_ == DelayKind::kConst ? a_ : core::Time{};
  }
  void apply(const LinkInput&, std::size_t link, std::uint8_t, Verdict& v) override {
    const auto a = static_cast<double>(a_.count_ns());
    const auto b = static_cast<double>(b_.count_ns());
    switch (kind_) {
      case DelayKind::kConst:
        v.latency = add_latency(v.latency, a_);
        return;
      case DelayKind::kUniform: {
        // Uniform on [lo, hi) in whole nanoseconds (lo, hi <= kMaxLatency).
        const double span = b - a;
        v.latency = add_latency(
            v.latency, core::Time::ns(a_.count_ns() + static_cast<std::int64_t>(std::floor(
                                                          span * rngs_[link].uniform01()))));
        return;
      }
      case DelayKind::kNormal: {
        const double x =
            rngs_[link].truncated_normal(a, b, 0.0, std::numeric_limits<double>::max());
        v.latency = add_latency(v.latency, drawn_delay(x));
        return;
      }
      case DelayKind::kExp:
        v.latency = add_latency(v.latency, drawn_delay(rngs_[link].exponential(a)));
        return;
    }
  }

 private:
  DelayKind kind_;
  core::Time a_;
  core::Time b_;
};

std::unique_ptr<Stage> make_delay(StageArgs& a) {
  const std::string_view kind = a.word(0, "kind", "const, uniform, normal or exp");
  if (kind == "const") {
    return std::make_unique<DelayStage>(DelayKind::kConst, a.time(1, "d", std::nullopt, false),
                                        core::Time{});
  }
  if (kind == "uniform") {
    const core::Time lo = a.time(1, "lo", std::nullopt, false);
    const core::Time hi = a.time(2, "hi", std::nullopt, false);
    if (hi < lo) {
      StageArg& h = a.arg_of(2, "hi");
      a.bad(h, "hi (" + hi.to_string() + ") must be >= lo (" + lo.to_string() + ")");
    }
    return std::make_unique<DelayStage>(DelayKind::kUniform, lo, hi);
  }
  if (kind == "normal") {
    const core::Time mean = a.time(1, "mean", std::nullopt, false);
    const core::Time sd = a.time(2, "sd", std::nullopt, false);
    return std::make_unique<DelayStage>(DelayKind::kNormal, mean, sd);
  }
  if (kind == "exp") {
    return std::make_unique<DelayStage>(DelayKind::kExp, a.time(1, "mean", std::nullopt, true),
                                        core::Time{});
  }
  StageArg& k = a.arg_of(0, "kind");
  a.bad(k, "unknown kind \"" + std::string(kind) + "\" (expected const, uniform, normal or exp)");
}

}  // namespace

std::unique_ptr<Stage> make_const_delay_stage(core::Time d) {
  return std::make_unique<DelayStage>(DelayKind::kConst, d, core::Time{});
}

extern const StageEntry kStage_delay{
    "delay",
    "delay(const, d) | delay(uniform, lo, hi) | delay(normal, mean, sd) | delay(exp, mean)",
    "delay(uniform, 0ms, 200ms)", make_delay};

}  // namespace waggle::net
