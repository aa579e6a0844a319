// range(r) and ideal: the unit disk.

#include "net/stages/stage_kit.h"

namespace waggle::net {
namespace {

class RangeStage final : public Stage {
 public:
  explicit RangeStage(double r_m) : r_m_(r_m), r_sq_(r_m * r_m) {}
  std::string_view name() const override { return "range"; }
  std::string describe() const override { return "range(" + core::format_number(r_m_) + ")"; }
  double reach_m() const override { return r_m_; }
  bool fixed() const override { return true; }
  void apply(const LinkInput& in, std::size_t, std::uint8_t self, Verdict& v) override {
    // ARGoS: received when distance < r; exactly r is out.
    if (!(in.distance_sq_m2 < r_sq_)) drop(v, self);
  }

 private:
  double r_m_;
  double r_sq_;
};

std::unique_ptr<Stage> make_range(StageArgs& a) {
  return std::make_unique<RangeStage>(
      a.real(0, "r", std::nullopt, {0.0, kInf, true, true}, "m", "range in m"));
}

}  // namespace

std::unique_ptr<Stage> make_range_stage(double r_m) { return std::make_unique<RangeStage>(r_m); }

namespace {

// ideal: the unit disk of the default range.
std::unique_ptr<Stage> make_ideal(StageArgs& a) {
  if (!a.text().args.empty())
    a.fail(a.text().args[0].col, a.text().args[0].len, "ideal takes no parameters");
  return make_range_stage(a.defaults().range_m);
}

}  // namespace

extern const StageEntry kStage_ideal{
    "ideal", "unit disk of the default range (2 m); default latency one tick", "ideal", make_ideal};
extern const StageEntry kStage_range{"range", "range(r): lost unless distance < r (m)",
                                     "range(1.5)", make_range};

}  // namespace waggle::net
