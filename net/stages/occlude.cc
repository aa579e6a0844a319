// occlude: bodies between sender and receiver block the link.

#include <atomic>
#include <cmath>
#include <cstdint>
#include <cstring>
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
// |P - S|^2 = t^2 L^2 + distance^2 < L^2 + radius^2.
//
// Cost: the bodies near a sender are gathered once per broadcast into rings of
// equal width in squared distance (a counting sort, not a full sort, and no
// square root), held as arrays; block_links() decides a broadcast's links
// with one gather, made by the medium in the same pass that finds the
// receivers (LinkInput::near), so neither a second search of its spatial
// hash nor a call per receiver for its position is needed.
// A link tests the bodies nearest first, four at a time without branches, and
// stops at the first four holding a blocker or at the end of the last ring
// near enough to block. In a jam most links are
// blocked by one of the sender's nearest bodies, so most stop early. Any body
// that blocks drops the link, so the order of the tests changes the cost
// only, never the verdict.
// Measured and dropped (wall time of 10,000-tick set 9 runs under `text`):
// an angular index of the bodies (the cone of directions each can block,
// in 64 sectors, and per sector the nearest body covering it wholly) cut
// the instructions per link by two thirds but took 1.1 to 1.3 times as
// long (unpaired runs), its divisions and data-dependent branches costing
// far more cycles than instructions; covers from the nearest bodies tried
// before this scan, 1.06 times as long (paired); the bodies split by
// octant with the three octants behind the sender skipped, 1.08 times as
// long (paired: the scans lose their shared early exit).
// Four doubles as one vector (one AVX2 register, two SSE2 or NEON ones),
// and the lane masks their comparisons give. (Loaded in place: a function
// returning one would change the ABI between the clones below.)
using V4 = double __attribute__((vector_size(32)));
using M4 = std::int64_t __attribute__((vector_size(32)));
#define WAGGLE_LOAD4(v, p) std::memcpy(&(v), (p), sizeof(V4))
// The scan is built twice on x86-64, for AVX2 (four doubles a register) and
// for the baseline (two); the loader picks one for the processor it runs on.
// Both do the same IEEE operations lane by lane (no fused multiply-add:
// -ffp-contract=off, and the AVX2 clone does not enable FMA), so the
// verdicts are the same bit for bit on every machine.
#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__)
#define WAGGLE_SCAN_CLONES __attribute__((target_clones("avx2", "default")))
#else
#define WAGGLE_SCAN_CLONES
#endif

// What one thread gathered for one sender: the bodies near it, relative to
// it, ring by ring. Each thread has its own (a two-phase run decides its
// broadcasts' links on several threads at once), tagged with the stage, the
// layout and its version and the sender it was gathered for.
class Gathered {
 public:
  // Whether a body gathered for the current sender blocks its link to `r`.
  bool blocked(const Body& r) const;
  // Gathers the bodies near `sender` unless this thread already holds them.
  void gather(std::uint64_t stage, const NodeLayout& layout, NodeId sender);
  // Sorts the bodies of a neighbourhood (relative to the sender at the
  // origin; its receivers are not read) into rings. The medium's, or the one
  // gather() made.
  void take(const Neighbourhood& nb, double max_r2);
  // Forgets what gather() held (take() replaced it).
  void forget() { stage_ = 0; }
  // Whether a body blocks the link to the receiver at (dx, dy) from the sender.
  bool blocked_at(double dx, double dy, NodeId receiver) const;

 private:
  static constexpr int kRings = 32;
  static constexpr std::size_t kPad = 12;  // entries past the last body, blocking nothing

  // Reused buffers: no allocation once warmed up.
  std::vector<Body> bodies_;
  std::vector<double> gx_, gy_, gd2_, gr2_;  // gather()'s neighbourhood
  std::vector<NodeId> gid_;
  std::vector<std::uint8_t> ring_;          // take(): each body's ring
  std::vector<double> px_, py_, d2_, r2_;  // ring by ring
  std::vector<NodeId> id_;
  std::uint32_t ring_begin_[kRings + 1] = {};
  std::uint64_t stage_ = 0;  // 0: nothing gathered yet
  const NodeLayout* layout_ = nullptr;
  std::uint64_t version_ = 0;
  NodeId sender_ = 0;
  double sx_ = 0.0, sy_ = 0.0, max_r2_ = 0.0;
  double scale_ = 0.0;  // rings per m^2 of squared distance from the sender
};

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
    t_gathered.gather(id_, *in.layout, in.sender);
    if (t_gathered.blocked(in.layout->body(in.receiver))) drop(v, self);
  }
  // One broadcast's links: the bodies near the sender are gathered once.
  void block_links(const LinkInput& cast, std::span<const NodeId> receivers, std::uint8_t self,
                   std::span<std::uint8_t> cause) override {
    if (cast.layout == nullptr || !(cast.layout->max_radius_m() > 0.0)) return;
    const NodeLayout& layout = *cast.layout;
    Gathered& g = t_gathered;
    if (cast.near != nullptr) {
      // The medium gathered the bodies with the receivers: no second search
      // of its spatial hash, no call per receiver for its position.
      const Neighbourhood& nb = *cast.near;
      const double max_r = layout.max_radius_m();
      g.forget();
      g.take(nb, max_r * max_r);
      for (std::size_t j = 0; j < receivers.size(); ++j) {
        if (cause[j] == kKept && g.blocked_at(nb.rx[j], nb.ry[j], receivers[j])) cause[j] = self;
      }
      return;
    }
    g.gather(id_, layout, cast.sender);
    for (std::size_t j = 0; j < receivers.size(); ++j) {
      if (cause[j] == kKept && g.blocked(layout.body(receivers[j]))) cause[j] = self;
    }
  }

 private:
  const std::uint64_t id_ = g_next_stage.fetch_add(1, std::memory_order_relaxed);
};

bool Gathered::blocked(const Body& r) const { return blocked_at(r.x_m - sx_, r.y_m - sy_, r.id); }

WAGGLE_SCAN_CLONES bool Gathered::blocked_at(double dx, double dy, NodeId receiver) const {
  const double len_sq = dx * dx + dy * dy;
  if (!(len_sq > 0.0)) return false;  // no segment between two nodes at one point
  const double limit = len_sq + max_r2_;
  // A body that can block has d2 < limit, so it lies in a ring up to
  // floor(limit * scale_): the product is monotone and is the one the rings
  // were filled with. The scan stops at that ring's end.
  const double q = limit * scale_;
  const std::uint32_t e = ring_begin_[(q < kRings ? static_cast<int>(q) : kRings - 1) + 1];
  // Branch-free in fours, nearest first: a jam's nearest bodies block most
  // links. (The receiver itself has along == len_sq; its id is tested as
  // well, in case a compiler contracts the two products differently.)
  // Whole fours go to one vector (two registers without AVX2); the
  // operations are the scalar ones lane by lane, so the verdict is the same
  // bit for bit.
  const V4 vdx = {dx, dx, dx, dx}, vdy = {dy, dy, dy, dy}, vlen = {len_sq, len_sq, len_sq, len_sq},
           vlimit = {limit, limit, limit, limit}, vzero = {0.0, 0.0, 0.0, 0.0};
  // The arrays carry kPad entries past the last body that block nothing
  // (d2 = +inf), and a body past the last ring near enough has d2 >= limit:
  // reading whole fours beyond either changes no verdict. The first three
  // fours are read without a branch between them: most blocked links are
  // blocked there (in set 9's jam 84% of links are blocked, and the scan of
  // one stops after 8.3 bodies on average), so the one branch after them
  // mostly goes one way.
  // Measured against two fours and against four, paired: 0.96 and 1.03.
  const auto four = [&](std::uint32_t j) {
    V4 px, py, d2, r2;
    WAGGLE_LOAD4(px, &px_[j]);
    WAGGLE_LOAD4(py, &py_[j]);
    WAGGLE_LOAD4(d2, &d2_[j]);
    WAGGLE_LOAD4(r2, &r2_[j]);
    const V4 along = px * vdx + py * vdy;
    const V4 cross = px * vdy - py * vdx;
    const M4 m = (d2 < vlimit) & (along > vzero) & (along < vlen) & (cross * cross < r2 * vlen);
    return ((m[0] != 0) & (id_[j] != receiver)) | ((m[1] != 0) & (id_[j + 1] != receiver)) |
           ((m[2] != 0) & (id_[j + 2] != receiver)) | ((m[3] != 0) & (id_[j + 3] != receiver));
  };
  bool hit = four(0) | four(4) | four(8);
  for (std::uint32_t j = 12; j < e && !hit; j += 4) hit = four(j);
  return hit;
}

// The bodies near `sender` (all but the sender within reach + max radius),
// relative to it, in rings by distance; kept while the stage, the sender and
// the layout stay the same (the links of one broadcast).
void Gathered::gather(std::uint64_t stage, const NodeLayout& layout, NodeId sender) {
  if (stage == stage_ && &layout == layout_ && layout.version() == version_ && sender == sender_)
    return;
  stage_ = stage;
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

  // Relative positions and squared distances, as the medium's neighbourhood has them.
  gx_.clear();
  gy_.clear();
  gd2_.clear();
  gr2_.clear();
  gid_.clear();
  for (const Body& b : bodies_) {
    if (b.id == sender) continue;
    const double px = b.x_m - sx_;
    const double py = b.y_m - sy_;
    gx_.push_back(px);
    gy_.push_back(py);
    gd2_.push_back(px * px + py * py);
    gr2_.push_back(b.radius_m * b.radius_m);
    gid_.push_back(b.id);
  }
  take(Neighbourhood{gx_, gy_, gd2_, gr2_, gid_, {}, {}}, max_r2_);
}

void Gathered::take(const Neighbourhood& nb, double max_r2) {
  max_r2_ = max_r2;
  const std::size_t m = nb.bid.size();
  // Counting sort into kRings rings of equal width in squared distance (out
  // to the farthest body): nearest first, without a square root.
  double far_d2 = 0.0;
  for (const double d2 : nb.bd2) far_d2 = d2 > far_d2 ? d2 : far_d2;
  const double scale = far_d2 > 0.0 ? kRings / far_d2 : 0.0;
  scale_ = scale;
  std::uint32_t count[kRings + 1] = {};
  ring_.resize(m);
  for (std::size_t j = 0; j < m; ++j) {
    const double q = nb.bd2[j] * scale;
    const int k = q < kRings ? static_cast<int>(q) : kRings - 1;
    ring_[j] = static_cast<std::uint8_t>(k);
    ++count[k + 1];
  }
  for (int k = 0; k < kRings; ++k) ring_begin_[k + 1] = ring_begin_[k] + count[k + 1];
  px_.resize(m + kPad);
  py_.resize(m + kPad);
  d2_.resize(m + kPad);
  r2_.resize(m + kPad);
  id_.resize(m + kPad);
  std::uint32_t at[kRings];
  for (int k = 0; k < kRings; ++k) at[k] = ring_begin_[k];
  for (std::size_t j = 0; j < m; ++j) {
    const std::uint32_t i = at[ring_[j]]++;
    px_[i] = nb.bx[j];
    py_[i] = nb.by[j];
    d2_[i] = nb.bd2[j];
    r2_[i] = nb.br2[j];
    id_[i] = nb.bid[j];
  }
  for (std::size_t i = m; i < m + kPad; ++i) {
    px_[i] = py_[i] = r2_[i] = 0.0;
    d2_[i] = kInf;
    id_[i] = 0;
  }
}

std::unique_ptr<Stage> make_occlude(StageArgs&) { return std::make_unique<OccludeStage>(); }

}  // namespace

extern const StageEntry kStage_occlude{
    "occlude",
    "occlude: lost when another node's body blocks the line (not applied by channel sample)",
    "occlude", make_occlude};

}  // namespace waggle::net
