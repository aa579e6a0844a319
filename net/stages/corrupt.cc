// corrupt(p, bits): bit flips.

#include <algorithm>
#include <cstdint>
#include <utility>

#include "net/frame.h"
#include "net/stages/stage_kit.h"

namespace waggle::net {
namespace {

class CorruptStage final : public RandomStage {
 public:
  CorruptStage(double p, int bits) : p_(p), bits_(bits) {}
  std::string_view name() const override { return "corrupt"; }
  std::string describe() const override {
    return "corrupt(" + core::format_number(p_) + ", " + std::to_string(bits_) + ")";
  }
  void apply(const LinkInput&, std::size_t link, std::uint8_t, Verdict& v) override {
    core::Rng& rng = rngs_[link];
    if (!(rng.uniform01() < p_)) return;
    // `bits_` distinct positions of the frame's (48 for the paper's packet):
    // a partial Fisher-Yates shuffle. A shorter frame has all its bits flipped.
    const int frame_bits = static_cast<int>(v.bytes.size()) * 8;
    const int flips = std::min(bits_, frame_bits);
    std::uint16_t order[kMaxFrameBits];
    for (int i = 0; i < frame_bits; ++i) order[i] = static_cast<std::uint16_t>(i);
    for (int i = 0; i < flips; ++i) {
      const int j = i + static_cast<int>(rng.below(static_cast<std::uint64_t>(frame_bits - i)));
      std::swap(order[i], order[j]);
      const int bit = order[i];
      v.bytes[static_cast<std::size_t>(bit / 8)] ^= static_cast<std::uint8_t>(1u << (bit % 8));
    }
    v.corrupted = flips > 0;
  }

  static constexpr int kMaxFrameBits = static_cast<int>(kMaxFrameBytes) * 8;

 private:
  double p_;
  int bits_;
};

std::unique_ptr<Stage> make_corrupt(StageArgs& a) {
  const double p = a.prob(0, "p");
  const int bits = a.integer(1, "bits", 1, 1, static_cast<int>(kMaxFrameBytes) * 8);
  return std::make_unique<CorruptStage>(p, bits);
}

}  // namespace

extern const StageEntry kStage_corrupt{
    "corrupt", "corrupt(p, bits=1): with probability p flip `bits` bits of the frame", "corrupt(0.1, 3)",
    make_corrupt};

}  // namespace waggle::net
