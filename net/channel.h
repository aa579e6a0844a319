#pragma once
// Channel: the per-link verdict of the emulated radio. An ordered pipeline of
// stages, built from a spec string, decides for one (sender, receiver, frame,
// time) link whether the frame arrives, when, and what it looks like.
//
// Spec grammar (whitespace is ignored; '|' joins stages, applied in order):
//   spec  := "ideal" | stage ( "|" stage )*
//   stage := name [ "(" arg ( "," arg )* ")" ]
//   arg   := [ key "=" ] value            (positional args come first)
// Example: "range(2) | bernoulli(0.1) | delay(const, 200ms)". A spec has at
// most 253 stages (kMaxSpecStages), counted as written.
//
// Units: lengths in metres ("2" or "2m"); times need a unit, one of ns, us,
// ms, s ("200ms", "1.5s"; a bare "0" is allowed) and are at most 10^6 s
// (kMaxLatency); probabilities are plain numbers in [0, 1]; decibels are plain
// numbers or end in "dB".
//
//   stage                    | parameters (units; default)         | effect
//   -------------------------+-------------------------------------+---------------------------
//   ideal                    | none                                | range(default_range_m)
//   range(r)                 | r > 0 (m)                           | lost unless distance < r
//   bernoulli(p)             | p in [0,1]                          | lost with probability p
//   logdistance(d50, n,      | d50 > 0 (m): median range;          | log-distance path loss,
//               sigma, max)  | n > 0: path-loss exponent (3);      | log-normal shadowing and
//                            | sigma >= 0 (dB): shadowing (4);     | a reception threshold
//                            | max > 0 (m): hard cut-off (where    | (below)
//                            |   P(receive) falls to 1e-6)         |
//   gilbert(p, r, h, k)      | p: P(good->bad), r: P(bad->good),   | Gilbert-Elliott burst
//                            |   both in (0,1]; h: P(receive|bad)  | loss, one chain per
//                            |   (0); k: P(receive|good) (1)       | directed link
//   gilbert(loss=L, burst=B) | L in (0,1): mean loss; B >= 1:      | the same with h=0, k=1,
//                            |   mean burst length (packets)       | r = 1/B, p = L r / (1-L)
//   corrupt(p, bits)         | p in [0,1]; bits in 1..256 (1)      | with probability p flips
//                            |                                     | `bits` distinct bits of
//                            |                                     | the frame (all of them
//                            |                                     | if it has fewer)
//   duplicate(p, extra)      | p in [0,1]; extra >= 0 (time; 1ms)  | with probability p a 2nd
//                            |                                     | copy arrives extra later
//   delay(const, d)          | d >= 0 (time)                       | latency += d
//   delay(uniform, lo, hi)   | 0 <= lo <= hi (time)                | latency += U[lo, hi)
//   delay(normal, mean, sd)  | mean >= 0, sd >= 0 (time)           | latency += N(mean, sd),
//                            |                                     |   conditioned on >= 0
//   delay(exp, mean)         | mean > 0 (time)                     | latency += Exp(mean)
//                            |                                     | (each delay's draw is cut
//                            |                                     | at 10^6 s, and the sum
//                            |                                     | saturates there)
//   occlude                  | none                                | lost when another node's
//                            |                                     | body blocks the line
//                            |                                     | (below)
//   collide(airtime)         | airtime > 0 (time); last stage only | ALOHA collisions (below)
//
// Defaults (ChannelDefaults): a spec without range or logdistance stage gets
// range(default_range_m) in front; a spec without a delay stage gets
// delay(const, default_latency) at the end. So "ideal" is the radio of docs/model.md:
// unit disk 2 m, no loss, latency one tick; and "bernoulli(0.1)" is ideal plus
// 10 % independent loss.
//
// logdistance: received power is Pt - PL(d0) - 10 n log10(d / d0) + X with
// X ~ N(0, sigma^2) dB drawn per packet, and a frame is received iff that is at
// least the threshold. Every (Pt, PL(d0), d0, threshold) collapses into the
// median range d50 = d0 10^((Pt - PL(d0) - threshold) / (10 n)), where the
// mean received power equals the threshold, so
//   P(receive | d) = Phi(10 n log10(d50 / d) / sigma)   (a step at d50 if sigma = 0).
// Shadowing is drawn afresh for every packet (no spatial correlation).
//
// gilbert: at each packet the link's chain first steps (good->bad with p,
// bad->good with r; the first packet's state is drawn from the stationary law),
// then the packet is received with k (good) or h (bad). Mean loss is
// (1 - k) r / (p + r) + (1 - h) p / (p + r); with h = 0, k = 1 the mean burst
// of consecutive losses is 1 / r packets.
//
// collide: a frame occupies its receiver during the `airtime` that ends at its
// arrival (starting no earlier than its send time). Frames whose intervals
// overlap at one receiver are all lost (ALOHA), including frames that are
// themselves collided and duplicate copies; frames lost by earlier stages do not
// occupy the receiver. The medium carries this out (see medium.h).
//
// occlude: the link is lost when the segment from sender to receiver passes
// through the body of a third node: a disc of that node's body radius (set on
// the medium by whoever owns the nodes; 0, the default, is no body) whose
// centre lies at distance < radius from the segment, with its closest point on
// the segment strictly between the two ends. Ties do not block: a disc that
// only touches the segment (distance exactly the radius), or whose closest
// point is exactly an end (a body beside the sender or the receiver, or
// behind one), leaves the link alone. Sender and receiver never block their
// own link, nor do nodes of radius 0. The stage reads the node layout through
// LinkInput::layout (a read-only view the medium gives, see NodeLayout); with
// no layout (a single link evaluated on its own, as by `waggle channel
// sample`) nothing blocks. It draws no random numbers, so its place in the
// pipeline changes only which stage a link's loss is counted against: written
// first, every blocked link counts as "occlude"; after range or bernoulli, a
// link those stages drop is counted against them. Cost: the bodies within
// reach + largest radius of the sender are gathered from the medium's spatial
// hash once per broadcast into rings of squared distance; each link tests
// those closer than its receiver (plus the largest radius), nearest ring
// first, and stops at the first that blocks. O(neighbours) per link at a
// bounded density; in a crowd a near body usually ends the search early. A
// channel of occlude, range and constant delay only decides all the links
// of a broadcast in one call (Channel::geometric()).
//
// Random streams: each stochastic stage draws from its own core::Rng stream per
// directed link, keyed by (run seed, "net.channel.<stage>.<k>", sender,
// receiver), where k counts earlier stochastic stages of the same name (0 for
// the first; a delay(const, ...) draws nothing and is not counted).
// Every stage sees every link the medium offers, even one an earlier stage has
// dropped (it still draws, and cannot revive it), so adding, removing or
// re-parameterising a stage never shifts another stage's draws, and two
// parameter points of one seed share common random numbers. Per-link state is
// created on first use.
//
// A Channel belongs to one medium (one run); it is not thread-safe.

#include <cstddef>
#include <cstdint>
#include <memory>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "core/rng.h"
#include "core/time.h"
#include "net/frame.h"
#include "net/radio_port.h"

namespace waggle::net {

// A spec that cannot be parsed. what() quotes the spec, says what is wrong and
// points at it with a caret line:
//   bad channel spec: unknown stage "bernuolli" at column 12
//     range(2) | bernuolli(0.1)
//                ^^^^^^^^^
class ChannelSpecError : public std::invalid_argument {
 public:
  ChannelSpecError(std::string_view spec, std::size_t column, std::size_t length,
                   const std::string& message);
  const std::string& spec() const { return spec_; }
  // 1-based column of the offending part, and its length (>= 1).
  std::size_t column() const { return column_; }
  std::size_t length() const { return length_; }
  // The message alone, without the quoted spec.
  const std::string& message() const { return message_; }

 private:
  std::string spec_;
  std::size_t column_;
  std::size_t length_;
  std::string message_;
};

// A node's body as the medium knows it: position (m) and body radius (m).
struct Body {
  NodeId id = 0;
  double x_m = 0.0;
  double y_m = 0.0;
  double radius_m = 0.0;
};

// A read-only view of where the nodes are, for stages whose verdict depends
// on nodes other than the link's two ends (occlude). The medium implements it
// over its spatial hash; it knows nodes, positions and radii, nothing more.
class NodeLayout {
 public:
  virtual ~NodeLayout() = default;
  // REQUIRES: id names a node.
  virtual Body body(NodeId id) const = 0;
  // At least the largest body radius of any node (0 when no node has a body).
  virtual double max_radius_m() const = 0;
  // Replaces `out` with the nodes of radius > 0 whose centre lies in the box
  // [x0, x1] x [y0, y1] (m), in a deterministic order (a layout may return
  // others too; callers test each body they get). Infinite bounds are allowed.
  virtual void bodies_in_box(double x0_m, double y0_m, double x1_m, double y1_m,
                             std::vector<Body>& out) const = 0;
  // The longest link the layout's owner offers (m; +inf if unbounded): a
  // body that blocks a link from a sender lies within reach + radius of it.
  virtual double reach_m() const = 0;
  // Changes whenever a position or a radius changes (or a node is added), so
  // a stage may keep what it found for one sender while it stays the same.
  virtual std::uint64_t version() const = 0;
};

// The nodes near one sender, as the medium gathers them once per broadcast
// for geometric stages (Channel::geometric()), relative to the sender (each
// coordinate is the node's minus the sender's, in m): every other node with a
// body (radius > 0) whose squared distance is below reach^2 + the largest
// radius^2, which holds every body that can block a link of the broadcast;
// and the relative position of each receiver, in the order of the receivers
// passed with it. The arrays live as long as the call they are passed to.
struct Neighbourhood {
  std::span<const double> bx, by, bd2, br2;  // bodies: position, squared distance and radius
  std::span<const NodeId> bid;
  std::span<const double> rx, ry;  // receivers' positions
};

// What the medium knows of one link when it asks for a verdict.
struct LinkInput {
  NodeId sender = 0;
  NodeId receiver = 0;
  double distance_sq_m2 = 0.0;  // squared distance between the two, m^2
  core::Time now;               // send time
  // The node layout, or null when the link is evaluated without one (then
  // stages that need it, like occlude, let the link through).
  const NodeLayout* layout = nullptr;
  // For Stage::block_links: the sender's neighbourhood, when the medium has
  // gathered it (else null, and a stage reads the layout instead).
  const Neighbourhood* near = nullptr;
};

// The verdict for one link. The medium presets bytes (the frame sent) and the
// rest to their defaults; stages edit it in order.
struct Verdict {
  bool delivered = true;
  std::uint8_t cause = 0;   // when !delivered: index of the stage that dropped it
  bool corrupted = false;   // bytes differ from the frame sent
  bool duplicated = false;  // a second copy arrives duplicate_extra after the first
  core::Time latency;       // send to arrival (of the first copy)
  core::Time duplicate_extra;
  core::Time airtime;  // > 0: subject to collisions (collide stage)
  Frame bytes{};
};

// The longest latency a channel gives a frame, and the largest time any stage
// parameter may be (10^6 s, about 11.6 days; a run of the paper is 10^4 s).
// The parser refuses larger times; a delay stage's random draw is cut at this
// value, and the latency summed over the delay stages saturates at it. So no
// spec the parser accepts can overflow the time arithmetic.
inline constexpr core::Time kMaxLatency = core::Time::s(1'000'000);

// The most stages a spec may write. A channel holds at most 255 (a verdict
// names the stage that dropped a frame in one byte), and the parser may add
// two the spec does not write: range in front and delay at the end.
inline constexpr std::size_t kMaxSpecStages = 253;

struct ChannelDefaults {
  double range_m = 2.0;                      // docs/model.md: r_k = 2 m
  core::Time latency = core::Time::ms(200);  // one tick
};

// One step of the pipeline. A new stage is one file in net/stages/ and one
// line in net/stages/list.h (see net/stages/stage_kit.h).
class Stage {
 public:
  virtual ~Stage() = default;
  // The stage's spec name ("bernoulli"), and a canonical spec of it with
  // every parameter ("bernoulli(0.1)"), which parses back to the same stage.
  virtual std::string_view name() const = 0;
  virtual std::string describe() const = 0;
  // Largest distance (m) at which this stage can let a frame through; +inf if
  // it does not depend on distance.
  virtual double reach_m() const;
  // True if the stage draws random numbers or keeps per-link state.
  virtual bool stateful() const { return false; }
  // True if the stage only drops links of length >= reach_m() and adds
  // fixed_latency() (range, delay(const, d)): such channels skip evaluate().
  virtual bool fixed() const { return false; }
  virtual core::Time fixed_latency() const { return {}; }
  // True if the stage reads LinkInput::layout (occlude).
  virtual bool uses_layout() const { return false; }
  // True if the stage only drops links, by what block_links() decides from
  // the links and the layout: it draws nothing, keeps no per-link state and
  // leaves bytes and latency alone (occlude). A channel of such stages and
  // fixed() ones asks block_links() once per broadcast instead of
  // evaluate() per link.
  virtual bool geometric() const { return false; }
  // For a geometric() stage: the links of one broadcast, from `cast.sender`
  // at `cast.now` to receivers[j] (cast's receiver and distance are unused). For each j whose cause[j] is kKept, sets
  // it to `self` when the stage drops the link (what apply() does to a delivered verdict). The default drops nothing.
  static constexpr std::uint8_t kKept = 0xFF;
  virtual void block_links(const LinkInput& cast, std::span<const NodeId> receivers, std::uint8_t self,
                           std::span<std::uint8_t> cause);
  // > 0: frames are subject to collisions at the receiver during this
  // airtime, which the medium carries out (collide). Such a stage must be
  // the last (it needs the final arrival time).
  virtual core::Time airtime() const { return {}; }
  // Called once per new directed link (link = dense index 0, 1, ...) before
  // its first apply(); `rng` is this stage's stream for the link.
  virtual void add_link(std::size_t link, core::Rng rng);
  // Edits `v` for one link. `link` is the dense link index when stateful(),
  // else unspecified. `self` is this stage's position in the pipeline.
  // Must draw the same way whether or not v.delivered is already false.
  virtual void apply(const LinkInput& in, std::size_t link, std::uint8_t self, Verdict& v) = 0;
};

class Channel {
 public:
  // REQUIRES: at least one stage; at most 255.
  explicit Channel(std::vector<std::unique_ptr<Stage>> stages);
  ~Channel();
  Channel(const Channel&) = delete;
  Channel& operator=(const Channel&) = delete;

  // Keys the random streams by `run_seed` and forgets all per-link state.
  void reset(std::uint64_t run_seed);

  // The verdict for one link. `v` must come preset (bytes = frame sent, other
  // fields default). O(stages), no allocation except on a link's first use.
  void evaluate(const LinkInput& in, Verdict& v);

  // Smallest reach over the stages: the medium offers only links shorter than this.
  double reach_m() const { return reach_m_; }
  // True when every verdict is "delivered, unchanged, after latency()" for
  // links shorter than reach_m() (range and constant delay only): the medium
  // may skip evaluate().
  bool deterministic() const { return deterministic_; }
  core::Time constant_latency() const { return constant_latency_; }
  // True when every stage is fixed() or geometric() and one at least is
  // geometric() (occlude | ideal): a link shorter than reach_m() is either
  // dropped by a geometric stage or delivered unchanged after
  // constant_latency(). block_links() decides which, as evaluate() would.
  bool geometric() const { return geometric_; }
  // REQUIRES: geometric(); the spans of one length. For the links of one
  // broadcast (see Stage::block_links), sets cause[j] to the index of the
  // first stage that drops link j (the cause evaluate() would give), or to
  // Stage::kKept when none does.
  void block_links(const LinkInput& cast, std::span<const NodeId> receivers, std::span<std::uint8_t> cause);
  // True when some stage reads the node layout (occlude): such a channel
  // needs the medium's node positions and body radii to decide a link.
  bool uses_layout() const { return uses_layout_; }
  // > 0 when the last stage is collide(airtime).
  core::Time collide_airtime() const { return airtime_; }

  std::size_t stage_count() const { return stages_.size(); }
  const Stage& stage(std::size_t i) const { return *stages_[i]; }
  // Canonical spec with every stage and parameter, e.g.
  // "range(2) | bernoulli(0.1) | delay(const, 200ms)"; parse_channel of it
  // gives the same channel.
  std::string describe() const;
  // Directed links that have per-link state so far.
  std::size_t link_count() const;

 private:
  struct LinkTable;
  std::vector<std::unique_ptr<Stage>> stages_;
  std::vector<Stage*> stateful_stages_;
  std::vector<std::uint8_t> geometric_stages_;
  std::vector<std::uint8_t> stateful_index_;
  std::vector<std::string> stream_names_;
  std::unique_ptr<LinkTable> links_;
  std::uint64_t run_seed_ = 0;
  double reach_m_;
  bool deterministic_ = false;
  bool geometric_ = false;
  bool uses_layout_ = false;
  core::Time constant_latency_;
  core::Time airtime_;
};

// Builds a channel from a spec (grammar and stages above). Throws
// ChannelSpecError for an unknown stage, a missing, extra, malformed or
// out-of-range parameter, a bad unit, or a misplaced collide.
std::unique_ptr<Channel> parse_channel(std::string_view spec, const ChannelDefaults& defaults = {});

// Names of the stages parse_channel knows, with a one-line synopsis each.
struct StageInfo {
  std::string_view name;
  std::string_view synopsis;
};
const std::vector<StageInfo>& known_stages();

}  // namespace waggle::net
