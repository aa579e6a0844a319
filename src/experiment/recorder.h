#pragma once
// Recorder: writes one run as a recording (experiment/recording.h) while it
// runs: the swarm every `every` ticks, the broadcasts sent in those ticks
// with each link's verdict, chosen robots' beliefs, and the sampled counters.
// The runner drives it (RunOptions::record_path); it only reads the run's
// state and observes the radio (net::LinkObserver) and the robots' reads
// (robots::ReadObserver), so a recorded run has the same results as an
// unrecorded one.
//
// A broadcast's frame is held until every link has a final verdict (lost,
// collided, or read by its receiver), or for kResolveTicks ticks at most;
// links still open then are written as kVerdictPending (delivered) or
// counted as travelling. At the run's end the links still in flight are
// listed (on_in_flight), so the frames written then have none travelling. Frames go to
// "<path>.partial", renamed to `path` by finish(); a recorder destroyed
// without finish() (a failed or abandoned run) deletes the partial file.

#include <cstdint>
#include <cstdio>
#include <deque>
#include <functional>
#include <span>
#include <string>
#include <string_view>
#include <unordered_map>
#include <vector>

#include "core/partial_files.h"
#include "experiment/recording.h"
#include "net/link_observer.h"
#include "net/medium.h"
#include "robots/forager.h"
#include "scenario/config.h"

namespace waggle::experiment {

struct IntervalRow;

class Recorder final : public net::LinkObserver, public robots::ReadObserver {
 public:
  static constexpr std::int64_t kResolveTicks = 100;
  static constexpr int kBeliefKeyframeEvery = 100;  // belief frames between keyframes

  // Opens "<path>.partial" (std::runtime_error naming the path if it cannot)
  // and writes the header. `stages` are the channel's stage labels (empty
  // without a radio); `belief_robots` are the robots whose beliefs are
  // recorded (empty: none). Throws std::invalid_argument naming
  // output.record_beliefs for an id out of range, one given twice, or any
  // robot under a controller that keeps no beliefs.
  Recorder(const std::string& path, const scenario::ModelConfig& config, std::vector<std::string> stages, int every,
           std::vector<int> belief_robots);
  // The same, writing to `sink` as the bytes are final instead of a file
  // (a live stream); finish() ends with the end frame.
  using Sink = std::function<void(std::string_view bytes)>;
  Recorder(Sink sink, const scenario::ModelConfig& config, std::vector<std::string> stages, int every,
           std::vector<int> belief_robots);
  ~Recorder() override;
  Recorder(const Recorder&) = delete;
  Recorder& operator=(const Recorder&) = delete;

  int every() const { return every_; }
  // Ticks done `ticks_done` is a recorded tick.
  bool records(std::int64_t ticks_done) const { return ticks_done % every_ == 0; }

  // The state after `ticks_done` ticks; `medium` (null without a radio)
  // for the external nodes on it (a nodes frame when there are any).
  void snapshot(std::int64_t ticks_done, const world::Arena& arena, const world::Swarm& swarm,
                std::span<const robots::Forager> foragers, const net::Medium* medium = nullptr);
  void sample(const IntervalRow& row);
  // Writes what is held, the end frame, and renames the file into place.
  void finish(std::uint64_t blocks, std::uint64_t inaccuracies, std::uint64_t hash, std::int64_t ticks);

  void on_send(std::int64_t sent_ns, net::NodeId sender, const net::Frame& frame, std::uint64_t links) override;
  void on_link(const net::LinkEvent& event) override;
  void on_read(int robot, std::size_t frames, std::span<const robots::Acceptance> verdicts) override;
  // At the run's end, before finish(): a link still in flight (from
  // net::Medium::for_each_in_flight), listed as pending with
  // kLinkInFlightAtEnd in its held frame.
  void on_in_flight(const net::LinkEvent& event);

 private:
  struct Held {  // a tick frame waiting for its links' verdicts
    TickFrame frame;
    bool snapped = false;     // its robots and blocks are filled in
    std::uint64_t open = 0;   // links without a final verdict
    std::vector<std::uint32_t> expected;  // per broadcast: its links
    std::string trailer;      // belief and sample frames that follow it
  };
  struct LinkRef {
    std::int64_t tick = 0;  // the held frame's ticks done
    std::uint32_t broadcast = 0;
    std::uint32_t link = 0;
  };
  // What both public constructors share: the settings, checked.
  Recorder(const scenario::ModelConfig& config, int every, std::vector<int> belief_robots);
  Held& held_for(std::int64_t ticks_done);
  Held* find_held(std::int64_t ticks_done);
  void resolve(const LinkRef& ref, std::uint8_t verdict);
  void add_link(const net::LinkEvent& e, std::int64_t ticks_done, std::uint32_t broadcast);
  void flush(std::int64_t now_ticks_done, bool all);
  void write(const std::string& bytes);
  struct BeliefTrack;  // below
  void record_beliefs(std::int64_t ticks_done, BeliefTrack& track, const robots::BeliefGrid& belief,
                      std::string& out);

  std::string path_, partial_;
  core::PartialFile partial_guard_;  // removed by a second Ctrl-C too
  std::FILE* file_ = nullptr;
  Sink sink_;
  bool finished_ = false;
  int every_;
  std::int64_t tick_ns_;
  std::deque<Held> held_;
  // (sender, sent tick) of a held broadcast -> its index in its frame.
  std::unordered_map<std::uint64_t, std::uint32_t> broadcast_at_;
  // Per receiver, its inbox's frames in order: where each one's verdict goes
  // (tick < 0: a broadcast that is not recorded).
  std::vector<std::deque<LinkRef>> inbox_refs_;
  // Links reported before their broadcast's on_send (drops and collisions at the send).
  std::vector<net::LinkEvent> early_;
  // Nodes beyond the robots (waggle emulate's external nodes) are recorded
  // by position only (nodes frames): their broadcasts are left out, and so
  // are the robots' links to them. Links to them lost during a robot's send, before its on_send.
  std::uint64_t early_external_ = 0;
  bool external(net::NodeId n) const { return n >= inbox_refs_.size(); }
  void drop_external(const net::LinkEvent& e);
  // Per recorded robot, its beliefs as last written: state, block, tau and
  // the tick, and how many belief frames it has (keyframes every
  // kBeliefKeyframeEvery).
  struct BeliefTrack {
    int robot = 0;
    std::vector<BeliefCell> shadow;
    std::int64_t shadow_tick = 0;
    int frames = 0;
  };
  std::vector<BeliefTrack> beliefs_;
  double rho_ = 0.0;
};

}  // namespace waggle::experiment
