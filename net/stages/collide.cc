// collide(airtime): ALOHA collisions, carried out by the medium.

#include "net/stages/stage_kit.h"

namespace waggle::net {
namespace {

class CollideStage final : public Stage {
 public:
  explicit CollideStage(core::Time airtime) : airtime_(airtime) {}
  std::string_view name() const override { return "collide"; }
  std::string describe() const override { return "collide(" + fmt_time(airtime_) + ")"; }
  void apply(const LinkInput&, std::size_t, std::uint8_t, Verdict& v) override {
    v.airtime = airtime_;
  }
  core::Time airtime() const override { return airtime_; }

 private:
  core::Time airtime_;
};

std::unique_ptr<Stage> make_collide(StageArgs& a) {
  return std::make_unique<CollideStage>(a.time(0, "airtime", std::nullopt, true));
}

}  // namespace

extern const StageEntry kStage_collide{
    "collide", "collide(airtime): ALOHA collisions at each receiver (last stage)", "collide(0.5ms)",
    make_collide};

}  // namespace waggle::net
