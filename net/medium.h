#pragma once
// Medium: the broadcast radio shared by all nodes of one run. It holds the
// nodes' positions (set by whoever moves them, like a mobility model), finds
// the receivers of a broadcast through a spatial hash (cells of size >= the
// channel's reach, so a send costs O(neighbours), not O(N)), asks the channel
// for a verdict per link and schedules the deliveries on the kernel as
// EventClass::kDelivery events. A delivery appends the bytes to the
// receiver's inbox.
//
// Semantics:
// - A sender never receives its own frame.
// - One send per port per slot: a send at time t is in slot floor(t / slot);
//   a second send in the same slot is refused (SendStatus::kRefusedSameSlot)
//   and counted, and nothing is transmitted.
// - Links of length >= channel.reach_m() are out of range; every other link
//   is offered to the channel, in a deterministic order.
// - A channel of fixed and geometric stages only (occlude | ideal) takes the
//   fixed-latency path too: the links in range of a broadcast go to
//   Channel::block_links() together, a blocked one is lost at the send
//   (counted and traced as the per-link path would), and the others travel
//   as one cast.
// - With the default "ideal" channel a frame sent at t arrives at t + slot for
//   every node at distance < 2 m, so it is read at the next tick (deliveries
//   run before ticks at equal times).
// - Per receiver, frames arrive in order of arrival time, ties in order of
//   send (the kernel is FIFO within a class); jitter may reorder them.
// - Deliveries that share an arrival time travel in one kernel event (a
//   batch), which keeps the order above: with a fixed latency, all the frames
//   sent in one slot arrive in one event. (Against other components' events
//   at the same instant and class, a batch runs where its first frame's event
//   would have run.)
//
// - Coalesced deliveries (coalesce_deliveries(true), for an owner that reads
//   at slot boundaries only, as the runner's sync mode does): the frames of a
//   per-link channel are not given one event each. Those arriving in
//   (t - slot, t - 1 ns] travel in one event at t - 1 ns, those arriving at
//   exactly t (a multiple of the slot) in one event at t, and each event
//   delivers its frames in order of arrival time, ties in order of send: the
//   order one event per distinct arrival time gives. So inboxes, trace rows
//   and counters are the same as without coalescing for an owner that sends
//   and reads inboxes at multiples of the slot and reads counters() there or
//   1 ns before (where the runner samples); only the kernel's event count
//   falls. A send off a slot boundary throws std::logic_error. Channels with
//   collisions (collide) are never coalesced: a collision is decided by the
//   order of arrivals as they happen.
//
// - Arrival times saturate at core::Time::max(): a frame sent so late that it
//   would arrive after the end of simulated time arrives at Time::max().
//
// - A channel with an occlude stage also reads the other nodes' positions and
//   body radii (set_body_radius) at the time of the send.
//
// Positions are read at the time of the send. Never-placed nodes sit at the
// origin. Pending delivery events point at the medium: it must outlive the
// simulator's runs. Not thread-safe; one medium per run and simulator.
//
// Cost: a send scans the 3 x 3 cells around the sender (O(neighbours) at a
// bounded density) and allocates nothing once buffers have warmed up (a
// stochastic channel also makes per-link state on a link's first use);
// deliveries cost one kernel event per distinct arrival time (coalesced: at
// most two per slot, plus a radix sort of each window's arrival times). A fixed-latency
// channel stores the frame once per broadcast and 4 bytes per receiver.

#include <cstdint>
#include <cstdio>
#include <deque>
#include <functional>
#include <iterator>
#include <memory>
#include <string>
#include <string_view>
#include <unordered_map>
#include <utility>
#include <vector>

#include "core/fields.h"
#include "core/parallel.h"
#include "core/simulator.h"
#include "core/time.h"
#include "net/channel.h"
#include "net/frame.h"
#include "net/link_observer.h"
#include "net/medium_counters.h"
#include "net/radio_port.h"

namespace waggle::net {

class TraceWriter;
class PcapWriter;

class Medium {
 public:
  // `slot` is the tick length (> 0): one send per port per slot. The channel's
  // random streams are keyed by run_seed. Throws std::invalid_argument for a
  // null channel or a non-positive slot.
  Medium(core::Simulator& sim, std::unique_ptr<Channel> channel, std::uint64_t run_seed,
         core::Time slot);
  // Discards (deletes) trace files not committed by close_traces().
  ~Medium();
  Medium(const Medium&) = delete;
  Medium& operator=(const Medium&) = delete;

  // A new node with the next id (0, 1, 2, ...) at the origin. The reference
  // stays valid for the medium's lifetime.
  RadioPort& add_node();
  std::size_t node_count() const { return ports_.size(); }
  // REQUIRES: id < node_count().
  RadioPort& port(NodeId id) { return *ports_[id]; }

  // Moves a node. O(1) (O(N) when it leaves the grid's bounds, which then
  // grow). Throws std::invalid_argument for an unknown id, a non-finite
  // coordinate or one beyond 1e9 m, or positions spread over more than 2^24
  // cells of the reach's size.
  void set_position(NodeId id, double x_m, double y_m);
  double x_m(NodeId id) const { return pos_[id].x; }
  double y_m(NodeId id) const { return pos_[id].y; }

  // Takes a node off the air (on = false): no broadcast reaches it and the
  // layout does not list it, until it is put back on (where set_position put
  // it last). Its sends still go out: its owner stops sending. A bridge's
  // node that left is off the air. O(1) (on: as set_position). Throws
  // std::invalid_argument for an unknown id.
  void set_on_air(NodeId id, bool on);
  // Whether a node is on the air (set_on_air). REQUIRES: id < node_count().
  bool on_air(NodeId id) const;

  // A node's body radius (m), 0 (no body) until set. Only a channel that
  // reads the node layout uses it (occlude: a body between sender and
  // receiver blocks the link; see channel.h). O(1). Throws
  // std::invalid_argument for an unknown id or a radius that is negative,
  // not finite or beyond 1e9 m.
  void set_body_radius(NodeId id, double radius_m);
  double body_radius_m(NodeId id) const { return radius_[id]; }
  // The read-only view of positions and radii that stages receive.
  const NodeLayout& layout() const { return layout_; }

  // The counters as of now. Counting the frames in flight costs
  // O(pending arrival times + frames in batches); nothing on the delivery path.
  const MediumCounters& counters() const;
  const Channel& channel() const { return *channel_; }
  core::Time slot() const { return slot_; }

  // Coalesce the deliveries of per-link channels into one event per window
  // (see "Coalesced deliveries" above). Off by default. Call before the first
  // send; a channel with collisions ignores it.
  void coalesce_deliveries(bool on);
  bool coalescing() const { return coalesce_; }

  // Traces. Each writes to "<path>.partial" and renames it to `path` in
  // close_traces(); a medium destroyed without close_traces() (a failed run)
  // deletes the partial file, so no half-written file is left that looks whole.
  // Throw std::runtime_error naming the path if it cannot be opened; opening a
  // second time replaces the first (discarding it).
  //
  // pcap: one record per transmission, time-stamped with simulated time: a
  // 12-byte header (sender, nodes offered the frame; the layout is in
  // net/trace.h) and the frame's bytes, link type DLT_USER0; readable by
  // tshark and Wireshark, decoded by tools/wireshark/waggle.lua.
  void open_pcap(const std::string& path);
  // CSV with header "time_ns,sender,receiver,verdict,cause,latency_ns": one
  // row per link verdict, written when final (drops at the send, deliveries
  // at arrival, collisions when detected). verdict is delivered, lost or
  // collided; cause is the stage name for lost, "collide" for collided, and
  // for delivered "", "corrupt", "duplicate" (the extra copy) or
  // "corrupt+duplicate"; time_ns is the send time; latency_ns is empty for lost.
  void open_trace(const std::string& path);
  // Flushes and renames the trace files into place. Throws std::runtime_error
  // naming the path on an I/O failure. Idempotent.
  void close_traces();

  // Reports every transmission and link verdict to `observer` (null: none),
  // the events the trace writes (net/link_observer.h). It must outlive the
  // medium or be detached. Observing changes nothing the medium decides.
  void observe_links(LinkObserver* observer) {
    observer_ = observer;
    watched_ = trace_ != nullptr || observer_ != nullptr;
  }
  // Every link still in flight now (sent, not yet delivered or collided):
  // `f` gets each as a LinkEvent (kDelivered, its corrupted and duplicate
  // flags, latency_ns -1: it has not arrived), in no particular order; as
  // many as counters().in_flight. For a run's end, when those frames will
  // never arrive (a recording lists them). O(frames in flight); changes
  // nothing.
  void for_each_in_flight(const std::function<void(const LinkEvent&)>& f) const;

  // Threads (null: none, the default). With them:
  //   - a batch of fixed-latency broadcasts with at least `min_links` links
  //     is delivered by `pool`'s threads, each filling the inboxes of its own
  //     range of nodes, so every inbox gets its frames in the order one
  //     thread would give them;
  //   - prepare() works: a fixed-latency or geometric channel's links of one
  //     send are decided ahead, on any thread.
  // No result changes either way. Traced or observed media do neither (their
  // reports keep their order). The pool must outlive the medium or be detached.
  void use_workers(core::WorkerPool* pool, std::size_t min_links = 8192) {
    pool_ = pool;
    pool_min_links_ = min_links;
  }

  // Decides ahead which nodes the port's next send reaches, when the channel
  // is fixed-latency or geometric (links decided by positions alone) and
  // use_workers() is on; else does nothing. May run for different ports on
  // several threads at once, while nothing moves a node or sends. transmit()
  // at the same simulated time and layout then uses the answer (the one it
  // would compute itself) instead of computing it; any other time it is
  // ignored.
  void prepare(RadioPort& port) const;

  // Called by RadioPort::send. Public for the port only.
  SendStatus transmit(RadioPort& port, const Frame& frame);

 private:
  struct Pos {
    double x = 0.0;
    double y = 0.0;
  };
  struct Item {  // one frame travelling to one receiver
    std::uint32_t frame = 0;  // into frames_
    bool alive = true;
    std::uint8_t flags = 0;  // kItemCorrupted, kItemDuplicate
    NodeId receiver = 0;
    NodeId sender = 0;
    std::int64_t sent_ns = 0;
  };
  struct Cast {  // a fixed-latency broadcast: its frame once, its receivers as a range
    Frame bytes{};
    NodeId sender = 0;
    std::uint32_t first = 0;  // into Batch::receivers
    std::uint32_t count = 0;
    std::int64_t sent_ns = 0;
  };
  struct Batch {                    // frames sharing one arrival time
    std::vector<Item> items;        // one per link (channels with per-link verdicts)
    std::vector<Cast> casts;        // one per broadcast (deterministic channels)
    std::vector<NodeId> receivers;  // 4 bytes per link for the casts
    bool carried = false;           // its delivery event carries one more frame
  };
  struct Timed {  // an item and its arrival time, for a coalesced window
    std::int64_t arrival_ns;
    Item item;
  };
  struct Window {  // coalesced frames delivered by one event at `at_ns`
    std::int64_t at_ns = 0;
    std::uint64_t ring_key = 0;  // its place in window_ring_ (modulo its size)
    std::vector<Timed> items;  // in order of send
  };
  struct Airborne {  // a frame occupying a receiver (collide)
    std::int64_t start_ns;
    std::int64_t end_ns;
    std::uint32_t batch;  // UINT32_MAX: already collided (still interferes)
    std::uint32_t item;
  };
  class Grid;
  // NodeLayout over pos_, radius_ and the spatial hash.
  class Layout final : public NodeLayout {
   public:
    explicit Layout(const Medium& m) : m_(m) {}
    Body body(NodeId id) const override;
    double max_radius_m() const override { return m_.max_radius_m_; }
    void bodies_in_box(double x0_m, double y0_m, double x1_m, double y1_m,
                       std::vector<Body>& out) const override;
    double reach_m() const override { return m_.reach_m_; }
    std::uint64_t version() const override { return m_.layout_version_; }
    // Calls f(id) for every node in the spatial hash's cells the box touches.
    template <class F>
    void for_box(double x0_m, double y0_m, double x1_m, double y1_m, F&& f) const;

   private:
    const Medium& m_;
  };

  // Frames of per-link channels in flight, one per broadcast (plus one per
  // corrupted copy), shared by its items through a 4-byte handle: an item and
  // the event that carries it stay small whatever the frame's length.
  std::uint32_t new_frame(const Frame& f);
  void release_frame(std::uint32_t h) {
    if (--frame_refs_[h] == 0) free_frames_.push_back(h);
  }

  // The pending batch arriving at arrival_ns among the recent ones, or none.
  std::uint32_t recent_batch(std::int64_t arrival_ns) const;
  // A new batch and its delivery event. With `first`, the event itself
  // carries that frame and the batch stays untouched unless others join it.
  std::uint32_t open_batch(std::int64_t arrival_ns, const Item* first);
  void add_item(std::int64_t arrival_ns, const Item& item, core::Time airtime);
  // transmit() under a channel with per-link draws; returns the links offered.
  std::uint64_t send_each_link(NodeId s, Pos p, const Frame& frame, core::Time now);
  void add_coalesced(std::int64_t arrival_ns, const Item& item);
  std::uint32_t open_window(std::int64_t at_ns, std::uint64_t ring_key);  // a new window and its event
  void deliver_window(std::uint32_t window);
  void deliver(std::uint32_t batch);
  // A send's links under a fixed-latency or geometric channel: the nodes in
  // reach of s into `out` (room for every node and one spare write), less the
  // links geometric stages block (lost(receiver, stage) for each, in order),
  // the rest kept in order at the front. Returns (in reach, kept). Reads
  // positions and layout only; `cause` is scratch of one byte per node.
  template <class Lost>
  std::pair<std::size_t, std::size_t> reach(NodeId s, core::Time now, NodeId* out, std::uint8_t* cause,
                                            Lost&& lost) const;
  // The part of reach() after the receivers are known: asks the geometric
  // stages, keeps the unblocked links in order at the front, returns how many.
  template <class Lost>
  std::size_t keep_unblocked(const LinkInput& cast, NodeId* out, std::size_t k, std::uint8_t* cause,
                             Lost&& lost) const;
  void deliver_first(std::uint32_t batch, const Item& first);
  void deliver_item(const Item& it, std::int64_t arrival_ns);
  void release(std::uint32_t batch);
  std::uint64_t frames_in_flight() const;
  void mark_filled(std::uint32_t b) { filled_[b / 64] |= std::uint64_t{1} << (b % 64); }
  bool is_filled(std::uint32_t b) const { return ((filled_[b / 64] >> (b % 64)) & 1) != 0; }
  void collide_at(NodeId receiver, std::int64_t start_ns, std::int64_t end_ns, std::uint32_t batch,
                  std::uint32_t item);
  void report(const LinkEvent& event);  // to the trace and the observer

  core::Simulator& sim_;
  std::unique_ptr<Channel> channel_;
  core::Time slot_;
  double reach_m_;
  double reach_sq_m2_;
  std::deque<RadioPort> port_store_;
  std::vector<RadioPort*> ports_;
  std::vector<Pos> pos_;
  std::vector<double> radius_;  // body radius per node, m
  double max_radius_m_ = 0.0;   // >= every radius_ (the largest ever set)
  std::uint64_t layout_version_ = 0;  // bumped by every change of a position or radius
  std::unique_ptr<Grid> grid_;
  Layout layout_{*this};
  // Batch storage is touched only when a batch has more than the frame its
  // event carries: with per-link jitter nearly every arrival time is unique,
  // and hundreds of thousands of batches in flight would otherwise cost a
  // cache miss or two per delivery. filled_ has bit b set when batch b holds
  // frames; the free list is a separate stack for the same reason.
  std::vector<Batch> batches_;
  std::vector<Item> carried_item_;  // per batch: the frame its event carries, if opened with one
  std::vector<Frame> frames_;
  std::vector<std::uint32_t> frame_refs_;   // items holding each frame
  std::vector<std::uint32_t> free_frames_;  // reused last-in first-out: warm in cache
  std::vector<std::uint64_t> filled_;
  std::vector<std::uint32_t> free_batches_;
  // The most recently made pending batches, (arrival, batch), newest last: a
  // frame whose arrival time matches joins that batch (after its items, so
  // per-receiver order stays send order); others get a new batch.
  std::vector<std::pair<std::int64_t, std::uint32_t>> recent_batches_;
  // Coalesced windows: storage, the free list and the pending ones by event
  // time (the last one looked up first: sends of one tick share windows).
  bool coalesce_ = false;
  std::vector<Window> windows_;
  std::vector<std::uint32_t> free_windows_;
  struct RingSlot {
    std::int64_t at_ns = 0;
    std::uint32_t window = UINT32_MAX;
  };
  static constexpr std::size_t kWindowRing = 8192;  // 4,096 slots ahead
  std::vector<RingSlot> window_ring_ = std::vector<RingSlot>(kWindowRing);
  std::unordered_map<std::int64_t, std::uint32_t> window_at_;  // pending windows off the ring
  std::vector<std::uint64_t> sort_key_;  // deliver_window's scratch
  std::vector<std::uint32_t> order_, order_tmp_;
  std::vector<NodeId> candidates_;
  std::vector<std::uint8_t> cause_;   // Channel::block_links's verdicts
  std::vector<std::vector<Airborne>> airborne_;  // per receiver, when colliding
  mutable MediumCounters counters_;
  std::vector<std::uint64_t> lost_by_stage_;
  std::unique_ptr<PcapWriter> pcap_;
  std::unique_ptr<TraceWriter> trace_;
  LinkObserver* observer_ = nullptr;
  bool watched_ = false;  // trace_ or observer_: link verdicts are reported
  core::WorkerPool* pool_ = nullptr;  // use_workers
  std::size_t pool_min_links_ = 0;
};

}  // namespace waggle::net
