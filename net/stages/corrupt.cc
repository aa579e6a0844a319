// corrupt(p, bits): bit flips.

#include <utility>

#include "net/packet.h"
#include "net/stages/stage_kit.h"

namespace waggle::net {
namespace {

class CorruptStage final : public RandomStage {
 public:
  CorruptStage(double p, int bits) : p_(p), bits_(bits) {}
  std::string_view name() const override { return "corrupt"; }
  std::string describe() const override {
    return "corrupt(" + fmt_num(p_) + ", " + std::to_string(bits_) + ")";
  }
  void apply(const LinkInput&, std::size_t link, std::uint8_t, Verdict& v) override {
    core::Rng& rng = rngs_[link];
    if (!(rng.uniform01() < p_)) return;
    // `bits_` distinct positions of 48: a partial Fisher-Yates shuffle.
    constexpr int kBits = static_cast<int>(kPacketSize) * 8;
    std::uint8_t order[kBits];
    for (int i = 0; i < kBits; ++i) order[i] = static_cast<std::uint8_t>(i);
    for (int i = 0; i < bits_; ++i) {
      const int j = i + static_cast<int>(rng.below(static_cast<std::uint64_t>(kBits - i)));
      std::swap(order[i], order[j]);
      const int bit = order[i];
      v.bytes[static_cast<std::size_t>(bit / 8)] ^= static_cast<std::uint8_t>(1u << (bit % 8));
    }
    v.corrupted = true;
  }

 private:
  double p_;
  int bits_;
};

std::unique_ptr<Stage> make_corrupt(StageArgs& a) {
  const double p = a.prob(0, "p");
  const int bits = a.integer(1, "bits", 1, 1, static_cast<int>(kPacketSize) * 8);
  return std::make_unique<CorruptStage>(p, bits);
}

}  // namespace

extern const StageEntry kStage_corrupt{
    "corrupt", "corrupt(p, bits=1): with probability p flip exactly `bits` bits", "corrupt(0.1, 3)",
    make_corrupt};

}  // namespace waggle::net
