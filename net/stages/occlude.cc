// occlude: bodies between sender and receiver block the link.

#include <algorithm>

#include "net/stages/stage_kit.h"

namespace waggle::net {
namespace {

// Blocked when the segment S -> R passes through another node's disc: the
// disc's centre P lies at distance < radius from the segment, with its
// closest point strictly between S and R (0 < t < 1 for S + t (R - S)).
// Without a division: t L^2 = (P - S) . (R - S) and distance^2 L^2 =
// ((P - S) x (R - S))^2, with L^2 = |R - S|^2. Such a P has
// |P - S|^2 = t^2 L^2 + distance^2 < L^2 + radius^2.
class OccludeStage final : public Stage {
 public:
  std::string_view name() const override { return "occlude"; }
  std::string describe() const override { return "occlude"; }
  bool uses_layout() const override { return true; }
  void apply(const LinkInput& in, std::size_t, std::uint8_t self, Verdict& v) override {
    // Draws nothing: a link already dropped needs no geometry.
    if (!v.delivered || in.layout == nullptr) return;
    const NodeLayout& layout = *in.layout;
    if (!(layout.max_radius_m() > 0.0)) return;
    gather(layout, in.sender);
    const Body r = layout.body(in.receiver);
    const double dx = r.x_m - sx_;
    const double dy = r.y_m - sy_;
    const double len_sq = dx * dx + dy * dy;
    if (!(len_sq > 0.0)) return;  // no segment between two nodes at one point
    const double limit = len_sq + max_r2_;
    for (const Near& b : near_) {
      if (!(b.d2 < limit)) break;                  // sorted by distance: no farther body can block
      const double along = b.px * dx + b.py * dy;  // t L^2
      if (!(along > 0.0 && along < len_sq) || b.id == in.receiver) continue;
      const double cross = b.px * dy - b.py * dx;  // distance L
      if (cross * cross < b.r2 * len_sq) {
        drop(v, self);
        return;
      }
    }
  }

 private:
  struct Near {  // a possible blocker, relative to the sender
    double d2;   // squared distance from the sender
    double px, py;
    double r2;
    NodeId id;
  };

  // The bodies near `sender` (all but the sender within reach + max radius),
  // nearest first; kept while the sender and the layout stay the same (the
  // links of one broadcast).
  void gather(const NodeLayout& layout, NodeId sender) {
    if (&layout == layout_ && layout.version() == version_ && sender == sender_) return;
    layout_ = &layout;
    version_ = layout.version();
    sender_ = sender;
    const Body s = layout.body(sender);
    sx_ = s.x_m;
    sy_ = s.y_m;
    const double max_r = layout.max_radius_m();
    max_r2_ = max_r * max_r;
    const double w = layout.reach_m() + max_r;
    layout.bodies_in_box(sx_ - w, sy_ - w, sx_ + w, sy_ + w, bodies_);
    near_.clear();
    for (const Body& b : bodies_) {
      if (b.id == sender) continue;
      const double px = b.x_m - sx_;
      const double py = b.y_m - sy_;
      near_.push_back(Near{px * px + py * py, px, py, b.radius_m * b.radius_m, b.id});
    }
    std::sort(near_.begin(), near_.end(), [](const Near& a, const Near& b) {
      return a.d2 < b.d2 || (a.d2 == b.d2 && a.id < b.id);
    });
  }

  // Reused buffers: no allocation once warmed up.
  std::vector<Body> bodies_;
  std::vector<Near> near_;
  const NodeLayout* layout_ = nullptr;
  std::uint64_t version_ = 0;
  NodeId sender_ = 0;
  double sx_ = 0.0, sy_ = 0.0, max_r2_ = 0.0;
};

std::unique_ptr<Stage> make_occlude(StageArgs&) { return std::make_unique<OccludeStage>(); }

}  // namespace

extern const StageEntry kStage_occlude{
    "occlude",
    "occlude: lost when another node's body blocks the line (not applied by channel sample)",
    "occlude", make_occlude};

}  // namespace waggle::net
