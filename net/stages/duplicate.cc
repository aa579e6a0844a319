// duplicate(p, extra): a second copy.

#include "net/stages/stage_kit.h"

namespace waggle::net {
namespace {

class DuplicateStage final : public RandomStage {
 public:
  DuplicateStage(double p, core::Time extra) : p_(p), extra_(extra) {}
  std::string_view name() const override { return "duplicate"; }
  std::string describe() const override {
    return "duplicate(" + core::format_number(p_) + ", " + fmt_time(extra_) + ")";
  }
  void apply(const LinkInput&, std::size_t link, std::uint8_t, Verdict& v) override {
    if (rngs_[link].uniform01() < p_) {
      v.duplicated = true;
      v.duplicate_extra = extra_;
    }
  }

 private:
  double p_;
  core::Time extra_;
};

std::unique_ptr<Stage> make_duplicate(StageArgs& a) {
  const double p = a.prob(0, "p");
  const core::Time extra = a.time(1, "extra", core::Time::ms(1), false);
  return std::make_unique<DuplicateStage>(p, extra);
}

}  // namespace

extern const StageEntry kStage_duplicate{
    "duplicate", "duplicate(p, extra=1ms): with probability p a second copy, `extra` later",
    "duplicate(0.1, 2ms)", make_duplicate};

}  // namespace waggle::net
