// bernoulli(p): independent loss.

#include "net/stages/stage_kit.h"

namespace waggle::net {
namespace {

class BernoulliStage final : public RandomStage {
 public:
  explicit BernoulliStage(double p) : p_(p) {}
  std::string_view name() const override { return "bernoulli"; }
  std::string describe() const override { return "bernoulli(" + core::format_number(p_) + ")"; }
  void apply(const LinkInput&, std::size_t link, std::uint8_t self, Verdict& v) override {
    if (rngs_[link].uniform01() < p_) drop(v, self);
  }

 private:
  double p_;
};

std::unique_ptr<Stage> make_bernoulli(StageArgs& a) {
  return std::make_unique<BernoulliStage>(a.prob(0, "p"));
}

}  // namespace

extern const StageEntry kStage_bernoulli{"bernoulli",
                                         "bernoulli(p): independent loss with probability p",
                                         "bernoulli(0.25)", make_bernoulli};

}  // namespace waggle::net
