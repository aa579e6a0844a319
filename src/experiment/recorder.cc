#include "experiment/recorder.h"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <iterator>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "core/fmath.h"
#include "experiment/interval.h"
#include "robots/controller.h"
#include "scenario/scenario.h"
#include "waggle/version.h"

namespace waggle::experiment {

using scenario::ModelConfig;
namespace {

std::uint64_t broadcast_key(std::int64_t ticks_done, net::NodeId sender) {
  return (static_cast<std::uint64_t>(ticks_done) << 32) | sender;
}

std::uint8_t verdict_of(robots::Acceptance a) {
  switch (a) {
    case robots::Acceptance::kIntegrated: return kVerdictIntegrated;
    case robots::Acceptance::kStale: return kVerdictStale;
    case robots::Acceptance::kMalformed: return kVerdictMalformed;
    case robots::Acceptance::kMinTau: return kVerdictMinTau;
    case robots::Acceptance::kState: return kVerdictState;
    case robots::Acceptance::kFiltered: return kVerdictFiltered;
  }
  return kVerdictPending;
}

std::string header_json(const ModelConfig& c, const std::vector<std::string>& stages, int every,
                        const std::vector<int>& belief_robots) {
  const world::GridGeometry g(c.arena.width_m, c.arena.height_m, c.arena.cell_m);
  nlohmann::ordered_json h;
  h["format"] = "waggle-recording";
  h["version"] = kRecordingVersion;
  h["waggle"] = waggle::kVersion;
  h["seed"] = std::to_string(c.run.seed);  // a string: JSON readers hold 53-bit integers
  h["ticks"] = c.run.ticks;
  h["tick_ms"] = c.run.tick_ms;
  h["record_every"] = every;
  h["resolve_ticks"] = Recorder::kResolveTicks;
  h["belief_robot"] = belief_robots.empty() ? -1 : belief_robots.front();
  h["belief_robots"] = belief_robots;
  h["controller"] = c.comm.controller;
  h["arena"] = {{"width_m", g.width_m()},
                {"height_m", g.height_m()},
                {"cell_m", c.arena.cell_m},
                {"cols", g.width()},
                {"rows", g.height()},
                {"nest", {{"x_m", c.arena.nest_center_x_m}, {"y_m", c.arena.nest_center_y_m},
                          {"width_m", c.arena.nest_width_m}, {"height_m", c.arena.nest_height_m}}},
                {"distribution", c.arena.distribution},
                {"source", {{"x0_m", c.arena.source_x0_m}, {"x1_m", c.arena.source_x1_m},
                            {"y0_m", c.arena.source_y0_m}, {"y1_m", c.arena.source_y1_m}}},
                {"blocks", c.arena.blocks}};
  h["robots"] = {{"count", c.robots.count},
                 {"radius_m", c.robots.radius_m},
                 {"los_cells", c.robots.los_cells},
                 {"max_speed_mps", c.robots.max_speed_mps},
                 {"explore_speed_mps", c.robots.explore_speed_mps}};
  h["memory"] = {{"rho", c.memory.rho}, {"forget_below", c.memory.forget_below}};
  h["channel"] = {{"spec", c.channel.effective_spec()}, {"range_m", c.channel.range_m}};
  h["stages"] = stages;
  h["states"] = std::vector<std::string>(std::begin(kRecordStateNames), std::end(kRecordStateNames));
  h["verdicts"] = std::vector<std::string>(std::begin(kRecordVerdictNames), std::end(kRecordVerdictNames));
  h["verdict_lost_base"] = static_cast<int>(kVerdictLostBase);
  h["belief_states"] = {"unknown", "empty", "has_block"};
  std::vector<std::string> fields;
  for (const auto& f : kIntervalRowFields) fields.emplace_back(f.name);
  h["series_fields"] = fields;
  return h.dump();
}

}  // namespace

Recorder::Recorder(const ModelConfig& config, int every, std::vector<int> belief_robots)
    : every_(every),
      tick_ns_(config.run.tick_ms * 1'000'000),
      inbox_refs_(static_cast<std::size_t>(config.robots.count)),
      rho_(config.memory.rho) {
  if (every < 1) throw std::invalid_argument("output.record_every: must be at least 1");
  try {
    scenario::check_belief_robots(belief_robots, config.robots.count,
                                  robots::controller_named(config.comm.controller).remembers());
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(std::string("output.record_beliefs: ") + e.what());
  }
  for (int id : belief_robots) beliefs_.push_back(BeliefTrack{id, {}, 0, 0});
}

Recorder::Recorder(const std::string& path, const ModelConfig& config, std::vector<std::string> stages, int every,
                   std::vector<int> belief_robots)
    : Recorder(config, every, belief_robots) {
  path_ = path;
  partial_ = path + ".partial";
  partial_guard_ = core::PartialFile(partial_);
  file_ = std::fopen(partial_.c_str(), "wb");
  if (file_ == nullptr) throw std::runtime_error("cannot open recording " + path + ": " + std::strerror(errno));
  write(FrameEncoder::file_start(header_json(config, stages, every, belief_robots)));
}

Recorder::Recorder(Sink sink, const ModelConfig& config, std::vector<std::string> stages, int every,
                   std::vector<int> belief_robots)
    : Recorder(config, every, belief_robots) {
  sink_ = std::move(sink);
  write(FrameEncoder::file_start(header_json(config, stages, every, belief_robots)));
}

Recorder::~Recorder() {
  if (file_ != nullptr) std::fclose(file_);
  if (!finished_ && !partial_.empty()) std::remove(partial_.c_str());
}

void Recorder::write(const std::string& bytes) {
  if (sink_) {
    sink_(bytes);
    return;
  }
  if (std::fwrite(bytes.data(), 1, bytes.size(), file_) != bytes.size()) {
    throw std::runtime_error("cannot write recording " + path_ + ": " + std::strerror(errno));
  }
}

Recorder::Held* Recorder::find_held(std::int64_t ticks_done) {
  if (held_.empty() || ticks_done < held_.front().frame.tick || ticks_done > held_.back().frame.tick) return nullptr;
  // Held frames are every_ ticks apart.
  const auto i = static_cast<std::size_t>((ticks_done - held_.front().frame.tick) / every_);
  if (i < held_.size() && held_[i].frame.tick == ticks_done) return &held_[i];
  return nullptr;
}

Recorder::Held& Recorder::held_for(std::int64_t ticks_done) {
  if (Held* h = find_held(ticks_done)) return *h;
  if (!held_.empty() && ticks_done < held_.front().frame.tick) {
    throw std::logic_error("Recorder: tick " + std::to_string(ticks_done) + " comes after its frame was written");
  }
  // Held frames stay every_ ticks apart (in async mode a robot may send in
  // tick k + 1 before another has finished tick k).
  std::int64_t next = held_.empty() ? ticks_done : held_.back().frame.tick + every_;
  for (; next <= ticks_done; next += every_) held_.emplace_back().frame.tick = next;
  return held_.back();
}

void Recorder::on_send(std::int64_t sent_ns, net::NodeId sender, const net::Frame& frame, std::uint64_t links) {
  if (external(sender)) return;
  links -= std::min(links, early_external_);
  early_external_ = 0;
  const std::int64_t ticks_done = sent_ns / tick_ns_ + 1;
  if (!records(ticks_done)) {
    early_.clear();
    return;
  }
  Held& h = held_for(ticks_done);
  const auto b = static_cast<std::uint32_t>(h.frame.broadcasts.size());
  RecordedBroadcast& rb = h.frame.broadcasts.emplace_back();
  rb.sender = sender;
  rb.sent_ns = sent_ns;
  rb.bytes.assign(frame.data(), frame.data() + frame.size());
  rb.links.reserve(links);
  h.expected.push_back(static_cast<std::uint32_t>(links));
  h.open += links;
  broadcast_at_[broadcast_key(ticks_done, sender)] = b;
  for (const net::LinkEvent& e : early_) {
    if (e.sender == sender && e.sent_ns == sent_ns) add_link(e, ticks_done, b);
  }
  early_.clear();
}

void Recorder::add_link(const net::LinkEvent& e, std::int64_t ticks_done, std::uint32_t b) {
  Held* h = find_held(ticks_done);
  if (h == nullptr) return;
  RecordedBroadcast& rb = h->frame.broadcasts[b];
  const auto li = static_cast<std::uint32_t>(rb.links.size());
  RecordedLink& l = rb.links.emplace_back();
  l.receiver = e.receiver;
  l.flags = e.flags;
  switch (e.fate) {
    case net::LinkFate::kLost:
      l.verdict = static_cast<std::uint8_t>(kVerdictLostBase + e.stage);
      --h->open;
      break;
    case net::LinkFate::kCollided:
      l.verdict = kVerdictCollided;
      --h->open;
      break;
    case net::LinkFate::kDelivered:
      l.verdict = kVerdictPending;  // until the receiver reads it
      inbox_refs_[e.receiver].push_back(LinkRef{ticks_done, b, li});
      break;
  }
}

void Recorder::drop_external(const net::LinkEvent& e) {
  const std::int64_t ticks_done = e.sent_ns / tick_ns_ + 1;
  if (!records(ticks_done)) return;
  const auto it = broadcast_at_.find(broadcast_key(ticks_done, e.sender));
  if (it == broadcast_at_.end()) {
    // Decided during the send: its on_send, next, counts one link fewer.
    if (e.fate != net::LinkFate::kDelivered) ++early_external_;
    return;
  }
  Held* h = find_held(ticks_done);
  if (h == nullptr) return;
  --h->expected[it->second];
  --h->open;
}

void Recorder::on_link(const net::LinkEvent& e) {
  if (external(e.sender)) return;
  if (external(e.receiver)) return drop_external(e);
  const std::int64_t ticks_done = e.sent_ns / tick_ns_ + 1;
  const bool recorded = records(ticks_done);
  if (recorded) {
    const auto it = broadcast_at_.find(broadcast_key(ticks_done, e.sender));
    if (it != broadcast_at_.end()) {
      add_link(e, ticks_done, it->second);
      return;
    }
    // A drop or collision decided during the send: its on_send comes next.
    if (e.fate != net::LinkFate::kDelivered) {
      early_.push_back(e);
      return;
    }
  }
  // Not recorded (or already written): keep the receiver's inbox order.
  if (e.fate == net::LinkFate::kDelivered) inbox_refs_[e.receiver].push_back(LinkRef{-1, 0, 0});
}

void Recorder::on_in_flight(const net::LinkEvent& e) {
  if (external(e.sender)) return;
  if (external(e.receiver)) return drop_external(e);
  const std::int64_t ticks_done = e.sent_ns / tick_ns_ + 1;
  if (!records(ticks_done)) return;
  const auto it = broadcast_at_.find(broadcast_key(ticks_done, e.sender));
  Held* h = it == broadcast_at_.end() ? nullptr : find_held(ticks_done);
  if (h == nullptr) return;  // written already, the link counted as travelling
  RecordedLink& l = h->frame.broadcasts[it->second].links.emplace_back();
  l.receiver = e.receiver;
  l.verdict = kVerdictPending;
  l.flags = static_cast<std::uint8_t>(e.flags | kLinkInFlightAtEnd);
  --h->open;
}

void Recorder::resolve(const LinkRef& ref, std::uint8_t verdict) {
  if (ref.tick < 0) return;
  Held* h = find_held(ref.tick);
  if (h == nullptr) return;  // written already, with the link pending
  RecordedLink& l = h->frame.broadcasts[ref.broadcast].links[ref.link];
  if (l.verdict == kVerdictPending) {
    l.verdict = verdict;
    --h->open;
  }
}

void Recorder::on_read(int robot, std::size_t frames, std::span<const robots::Acceptance> verdicts) {
  std::deque<LinkRef>& refs = inbox_refs_[static_cast<std::size_t>(robot)];
  for (std::size_t i = 0; i < frames && !refs.empty(); ++i) {
    const LinkRef ref = refs.front();
    refs.pop_front();
    resolve(ref, verdicts.empty() ? std::uint8_t{kVerdictDiscarded} : verdict_of(verdicts[i]));
  }
}

void Recorder::record_beliefs(std::int64_t ticks_done, BeliefTrack& track, const robots::BeliefGrid& belief,
                              std::string& out) {
  const int cells = belief.grid().cells();
  const bool key = track.frames % kBeliefKeyframeEvery == 0;
  ++track.frames;
  if (track.shadow.empty()) track.shadow.resize(static_cast<std::size_t>(cells));
  BeliefFrame f;
  f.tick = ticks_done;
  f.robot = static_cast<std::uint32_t>(track.robot);
  f.keyframe = key;
  const double decay = core::fm::pow(1.0 - rho_, static_cast<double>(ticks_done - track.shadow_tick));
  for (int i = 0; i < cells; ++i) {
    BeliefCell now;
    now.cell = static_cast<std::uint32_t>(i);
    now.state = static_cast<std::uint8_t>(static_cast<int>(belief.state(i)) -
                                          static_cast<int>(robots::CellState::kUnknown));
    now.block = belief.block(i);
    now.tau = static_cast<float>(belief.tau(i));
    BeliefCell& was = track.shadow[static_cast<std::size_t>(i)];
    // A delta frame lists the cells whose state or block changed, or whose
    // tau is not what decay alone would give (a new deposit or packet).
    const bool changed = now.state != was.state || now.block != was.block ||
                         std::fabs(static_cast<double>(now.tau) - static_cast<double>(was.tau) * decay) > 1e-6;
    if (key ? now.state != 0 : changed) f.cells.push_back(now);
    was = now;
  }
  track.shadow_tick = ticks_done;
  FrameEncoder::belief(out, f);
}

void Recorder::snapshot(std::int64_t ticks_done, const world::Arena& arena, const world::Swarm& swarm,
                        std::span<const robots::Forager> foragers, const net::Medium* medium) {
  Held& h = held_for(ticks_done);
  TickFrame& f = h.frame;
  f.blocks = arena.delivered();
  std::uint64_t inacc = 0;
  f.robots.resize(foragers.size());
  for (std::size_t i = 0; i < foragers.size(); ++i) {
    const robots::Forager& r = foragers[i];
    inacc += r.inaccuracies();
    RecordedRobot& out = f.robots[i];
    out.x = static_cast<float>(swarm.x(static_cast<int>(i)));
    out.y = static_cast<float>(swarm.y(static_cast<int>(i)));
    out.heading = static_cast<float>(swarm.heading(static_cast<int>(i)));
    out.state = static_cast<std::uint8_t>(r.state());
    out.carrying = r.carrying();
  }
  f.inaccuracies = inacc;
  f.block_cells.resize(static_cast<std::size_t>(arena.blocks()));
  for (int id = 1; id <= arena.blocks(); ++id) {
    f.block_cells[static_cast<std::size_t>(id - 1)] = arena.block_cell(static_cast<world::BlockId>(id));
  }
  h.snapped = true;
  if (medium != nullptr && medium->node_count() > foragers.size()) {
    NodesFrame nodes;
    nodes.tick = ticks_done;
    for (std::size_t id = foragers.size(); id < medium->node_count(); ++id) {
      const auto n = static_cast<net::NodeId>(id);
      if (!medium->on_air(n)) continue;
      nodes.nodes.push_back(RecordedNode{static_cast<std::uint32_t>(id), static_cast<float>(medium->x_m(n)),
                                         static_cast<float>(medium->y_m(n))});
    }
    if (!nodes.nodes.empty()) FrameEncoder::nodes(h.trailer, nodes);
  }
  for (BeliefTrack& track : beliefs_) {
    const robots::Forager& r = foragers[static_cast<std::size_t>(track.robot)];
    if (r.has_memory()) record_beliefs(ticks_done, track, r.belief(), h.trailer);
  }
  flush(ticks_done, false);
}

void Recorder::sample(const IntervalRow& row) {
  SampleFrame f;
  f.tick = row.tick;
  for (const auto& field : kIntervalRowFields) f.values.push_back(field.of(row));
  if (held_.empty()) {
    std::string out;
    FrameEncoder::sample(out, f);
    write(out);
  } else {
    FrameEncoder::sample(held_.back().trailer, f);
  }
}

void Recorder::flush(std::int64_t now_ticks_done, bool all) {
  std::string out;
  while (!held_.empty()) {
    Held& h = held_.front();
    const bool done = h.snapped && h.open == 0;
    if (!(all || done || (h.snapped && now_ticks_done - h.frame.tick >= kResolveTicks))) break;
    for (std::size_t b = 0; b < h.frame.broadcasts.size(); ++b) {
      RecordedBroadcast& rb = h.frame.broadcasts[b];
      rb.travelling = h.expected[b] - static_cast<std::uint32_t>(rb.links.size());
    }
    FrameEncoder::tick(out, h.frame, /*compress=*/true);
    out += h.trailer;
    for (const RecordedBroadcast& b : h.frame.broadcasts) broadcast_at_.erase(broadcast_key(h.frame.tick, b.sender));
    held_.pop_front();
  }
  if (!out.empty()) write(out);
}

void Recorder::finish(std::uint64_t blocks, std::uint64_t inaccuracies, std::uint64_t hash, std::int64_t ticks) {
  if (finished_) return;
  flush(ticks, true);
  std::string out;
  FrameEncoder::end(out, EndFrame{blocks, inaccuracies, hash, ticks});
  write(out);
  if (sink_) {
    finished_ = true;
    return;
  }
  const bool ok = std::fflush(file_) == 0;
  const bool closed = std::fclose(file_) == 0;
  file_ = nullptr;
  if (!ok || !closed) throw std::runtime_error("cannot write recording " + path_ + ": " + std::strerror(errno));
  if (std::rename(partial_.c_str(), path_.c_str()) != 0) {
    throw std::runtime_error("cannot write recording " + path_ + ": rename failed: " + std::strerror(errno));
  }
  partial_guard_.release();
  finished_ = true;
}

}  // namespace waggle::experiment
