// occlude: bodies between sender and receiver block the link.

#include <algorithm>
#include <array>
#include <atomic>
#include <iterator>
#include <cmath>
#include <cstdint>
#include <span>
#include <vector>

#include "net/stages/stage_kit.h"

namespace waggle::net {
namespace {

// Blocked when the segment S -> R passes through another node's disc: the
// disc's centre P lies at distance < radius from the segment, with its
// closest point strictly between S and R (0 < t < 1 for S + t (R - S)).
// Without a division: t L^2 = (P - S) . (R - S) and distance^2 L^2 =
// ((P - S) x (R - S))^2, with L^2 = |R - S|^2. Such a P has
// |P - S|^2 = t^2 L^2 + distance^2 < L^2 + radius^2. This predicate, in this
// floating-point form, is the verdict; everything below only decides which
// bodies need it.
//
// Cost: an angular index per broadcast. Seen from the sender, a body at
// distance d with radius r < d can block only receivers whose direction lies
// within the cone of half-angle asin(r / d) round the body's (the link's
// angle to the body has sine = distance / d < r / d, and along > 0 keeps it
// under 90 degrees). The index cuts the directions into kSectors sectors of a
// pseudo-angle (monotone in the angle, no trigonometry) and lists in each
// sector the bodies whose cone, widened by a margin far above rounding
// error, touches it. A receiver is tested against its own sector's list
// only: a body outside it cannot satisfy the predicate. And a sector that
// lies wholly inside a body's cone, narrowed by the margin, blocks every
// receiver farther than that body (along <= d L < L^2 and the cross product
// is well inside the bound): each sector keeps the nearest such body's
// squared distance, and a receiver beyond it is blocked without a scan. In a
// jam the sender's nearest neighbours cover most sectors, so most links are
// decided by one comparison. A body too wide for a cone (the sender inside
// or nearly inside it) is tested against every receiver.
// Any body that blocks drops the link, so what is scanned changes the cost
// only, never the verdict; the tests compare the index against a scan of
// every body with the same predicate.
constexpr int kSectors = 64;
constexpr double kSectorsPerUnit = kSectors / 4.0;  // the pseudo-angle runs over [0, 4)
// Margin on cone edges, in pseudo-angle units (at least as much angle, in
// radians): rounding moves an edge or a direction by about 1e-15.
constexpr double kEdgeMargin = 1e-6;
// sin^2 of the widest cone indexed (64 degrees); wider bodies go to every receiver.
constexpr double kWideSin2 = 0.81;
// A receiver beyond cover * (1 + this) in squared distance is farther than
// the covering body with room to spare for rounding.
constexpr double kCoverMargin = 2e-9;

constexpr auto no_cover() {
  std::array<double, kSectors> a{};
  for (double& c : a) c = kInf;
  return a;
}
constexpr std::array<double, kSectors> kNoCover = no_cover();

// Pseudo-angle of a nonzero vector in [0, 4], monotone in its angle from the
// x axis: the quadrant plus a ratio. Its derivative is between 1/2 and 1 per
// radian.
inline double pseudo_angle(double x, double y) {
  if (y >= 0.0) return x >= 0.0 ? y / (x + y) : 1.0 + (-x) / (y - x);
  return x <= 0.0 ? 2.0 + (-y) / (-x - y) : 3.0 + x / (x - y);
}

// floor(v) for v in (-kSectors, 2 kSectors + 1), without a libm call:
// truncation of the shifted, positive value.
inline int floor_int(double v) { return static_cast<int>(v + kSectors) - kSectors; }

inline int sector_of(double p) {
  const int k = static_cast<int>(p * kSectorsPerUnit);
  return k < kSectors ? k : kSectors - 1;
}

// The index of one broadcast's possible blockers, relative to its sender.
// Each thread has its own (a two-phase run decides its broadcasts' links on
// several threads at once). Reused buffers: no allocation once warmed up.
class Gathered {
 public:
  // Indexes `n` bodies (relative positions, squared distances and squared
  // radii; none is the sender). The arrays must outlive the blocked() calls.
  void index(const double* px, const double* py, const double* d2, const double* r2, const NodeId* id,
             std::size_t n, double max_r2);
  // Whether an indexed body blocks the link to the receiver at (dx, dy)
  // relative to the sender.
  bool blocked(double dx, double dy, NodeId receiver) const;
  // Gathers and indexes the bodies near `sender` from a layout, unless this
  // thread already holds them (tagged with the stage, the layout and its
  // version and the sender). Sets sx(), sy().
  void gather(std::uint64_t stage, const NodeLayout& layout, NodeId sender);
  // Forgets what gather() held (index() replaced it).
  void forget() { stage_ = 0; }
  double sx() const { return sx_; }
  double sy() const { return sy_; }

 private:
  bool hits(std::uint32_t j, double dx, double dy, double len_sq, double limit, NodeId receiver) const {
    const double px = px_[j], py = py_[j];
    const double along = px * dx + py * dy;  // t L^2
    const double cross = px * dy - py * dx;  // distance L
    return (d2_[j] < limit) & (along > 0.0) & (along < len_sq) & (cross * cross < r2_[j] * len_sq) &
           (id_[j] != receiver);
  }

  const double *px_ = nullptr, *py_ = nullptr, *d2_ = nullptr, *r2_ = nullptr;
  const NodeId* id_ = nullptr;
  double max_r2_ = 0.0;
  double cover_[kSectors];              // nearest covering body's d2 (widened), +inf if none
  std::uint32_t count_[kSectors] = {};  // bodies listed in each sector
  std::uint32_t stride_ = 0;            // sector k's bucket: list_[k * stride_, + count_[k])
  std::vector<std::uint32_t> list_;     // body indexes, a bucket per sector
  std::vector<std::uint32_t> wide_;     // bodies tested against every receiver

  // gather()'s own copies and its tag.
  std::vector<Body> bodies_;
  std::vector<double> opx_, opy_, od2_, or2_;
  std::vector<NodeId> oid_;
  std::uint64_t stage_ = 0;  // 0: nothing gathered
  const NodeLayout* layout_ = nullptr;
  std::uint64_t version_ = 0;
  NodeId sender_ = 0;
  double sx_ = 0.0, sy_ = 0.0;
};

inline bool Gathered::blocked(double dx, double dy, NodeId receiver) const {
  const double len_sq = dx * dx + dy * dy;
  if (!(len_sq > 0.0)) return false;  // no segment between two nodes at one point
  const int k = sector_of(pseudo_angle(dx, dy));
  if (len_sq > cover_[k]) return true;
  const double limit = len_sq + max_r2_;
  for (const std::uint32_t j : wide_) {
    if (hits(j, dx, dy, len_sq, limit, receiver)) return true;
  }
  const std::uint32_t* bucket = list_.data() + static_cast<std::size_t>(k) * stride_;
  for (std::uint32_t e = 0; e < count_[k]; ++e) {
    if (hits(bucket[e], dx, dy, len_sq, limit, receiver)) return true;
  }
  return false;
}

thread_local Gathered t_gathered;

// Stage ids for the tag: never reused, unlike addresses.
std::atomic<std::uint64_t> g_next_stage{1};

class OccludeStage final : public Stage {
 public:
  // Decides links on any thread: all it keeps between calls is per thread.
  std::string_view name() const override { return "occlude"; }
  std::string describe() const override { return "occlude"; }
  bool uses_layout() const override { return true; }
  bool geometric() const override { return true; }
  void apply(const LinkInput& in, std::size_t, std::uint8_t self, Verdict& v) override {
    // Draws nothing: a link already dropped needs no geometry.
    if (!v.delivered || in.layout == nullptr || !(in.layout->max_radius_m() > 0.0)) return;
    Gathered& g = t_gathered;
    g.gather(id_, *in.layout, in.sender);
    const Body r = in.layout->body(in.receiver);
    if (g.blocked(r.x_m - g.sx(), r.y_m - g.sy(), r.id)) drop(v, self);
  }
  // One broadcast's links: the bodies near the sender are indexed once.
  void block_links(const LinkInput& cast, std::span<const NodeId> receivers, std::uint8_t self,
                   std::span<std::uint8_t> cause) override {
    if (cast.layout == nullptr || !(cast.layout->max_radius_m() > 0.0)) return;
    Gathered& g = t_gathered;
    if (cast.near != nullptr) {
      const Neighbourhood& nb = *cast.near;
      const double max_r = cast.layout->max_radius_m();
      g.forget();
      g.index(nb.bx.data(), nb.by.data(), nb.bd2.data(), nb.br2.data(), nb.bid.data(), nb.bid.size(), max_r * max_r);
      for (std::size_t j = 0; j < receivers.size(); ++j) {
        if (cause[j] == kKept && g.blocked(nb.rx[j], nb.ry[j], receivers[j])) cause[j] = self;
      }
      return;
    }
    const NodeLayout& layout = *cast.layout;
    g.gather(id_, layout, cast.sender);
    for (std::size_t j = 0; j < receivers.size(); ++j) {
      if (cause[j] != kKept) continue;
      const Body r = layout.body(receivers[j]);
      if (g.blocked(r.x_m - g.sx(), r.y_m - g.sy(), r.id)) cause[j] = self;
    }
  }

 private:
  const std::uint64_t id_ = g_next_stage.fetch_add(1, std::memory_order_relaxed);
};

void Gathered::index(const double* px, const double* py, const double* d2, const double* r2, const NodeId* id,
                     std::size_t n, double max_r2) {
  px_ = px;
  py_ = py;
  d2_ = d2;
  r2_ = r2;
  id_ = id;
  max_r2_ = max_r2;
  std::copy(std::begin(kNoCover), std::end(kNoCover), cover_);
  std::uint32_t count[kSectors] = {};  // local: stores to the buckets cannot alias it
  wide_.clear();
  // A bucket per sector, room for every body in each: one pass, no sort.
  stride_ = static_cast<std::uint32_t>(n);
  if (list_.size() < n * kSectors) list_.resize(n * kSectors);
  std::uint32_t* const list = list_.data();
  const std::size_t stride = n;
  for (std::size_t j = 0; j < n; ++j) {
    // At the sender's own position a body blocks nothing (along = 0).
    if (!(d2[j] > 0.0)) continue;
    const double s2 = r2[j] / d2[j];
    if (!(s2 < kWideSin2)) {
      wide_.push_back(static_cast<std::uint32_t>(j));
      continue;
    }
    // The cone's edges: the body's direction turned by -/+ asin(r / d).
    const double s = std::sqrt(s2), c = std::sqrt(1.0 - s2);
    const double x = px[j], y = py[j];
    const double lo = pseudo_angle(x * c + y * s, y * c - x * s);
    double hi = pseudo_angle(x * c - y * s, y * c + x * s);
    if (hi < lo) hi += 4.0;  // the cone wraps past angle 0
    const int k0 = floor_int((lo - kEdgeMargin) * kSectorsPerUnit);
    const int k1 = std::min(floor_int((hi + kEdgeMargin) * kSectorsPerUnit), k0 + kSectors - 1);
    for (int k = k0; k <= k1; ++k) {
      const unsigned b = static_cast<unsigned>(k + kSectors) & (kSectors - 1);
      list[b * stride + count[b]++] = static_cast<std::uint32_t>(j);
    }
    // Sectors wholly inside the narrowed cone: [k / u, (k + 1) / u] within
    // [lo + margin, hi - margin].
    const int c0 = -floor_int(-(lo + kEdgeMargin) * kSectorsPerUnit);
    const int c1 = floor_int((hi - kEdgeMargin) * kSectorsPerUnit) - 1;
    const double cover = d2[j] * (1.0 + kCoverMargin);
    for (int k = c0; k <= c1; ++k) {
      double& cv = cover_[static_cast<unsigned>(k + kSectors) & (kSectors - 1)];
      cv = cover < cv ? cover : cv;
    }
  }
  std::copy(std::begin(count), std::end(count), count_);
}

// The bodies near `sender` (all but the sender within reach + max radius),
// relative to it, indexed; kept while the stage, the sender and the layout
// stay the same (the links of one broadcast).
void Gathered::gather(std::uint64_t stage, const NodeLayout& layout, NodeId sender) {
  if (stage == stage_ && &layout == layout_ && layout.version() == version_ && sender == sender_) return;
  stage_ = stage;
  layout_ = &layout;
  version_ = layout.version();
  sender_ = sender;
  const Body s = layout.body(sender);
  sx_ = s.x_m;
  sy_ = s.y_m;
  const double max_r = layout.max_radius_m();
  const double w = layout.reach_m() + max_r;
  layout.bodies_in_box(sx_ - w, sy_ - w, sx_ + w, sy_ + w, bodies_);
  opx_.clear();
  opy_.clear();
  od2_.clear();
  or2_.clear();
  oid_.clear();
  for (const Body& b : bodies_) {
    if (b.id == sender) continue;
    const double px = b.x_m - sx_;
    const double py = b.y_m - sy_;
    opx_.push_back(px);
    opy_.push_back(py);
    od2_.push_back(px * px + py * py);
    or2_.push_back(b.radius_m * b.radius_m);
    oid_.push_back(b.id);
  }
  index(opx_.data(), opy_.data(), od2_.data(), or2_.data(), oid_.data(), oid_.size(), max_r * max_r);
}

std::unique_ptr<Stage> make_occlude(StageArgs&) { return std::make_unique<OccludeStage>(); }

}  // namespace

extern const StageEntry kStage_occlude{
    "occlude",
    "occlude: lost when another node's body blocks the line (not applied by channel sample)",
    "occlude", make_occlude};

}  // namespace waggle::net
