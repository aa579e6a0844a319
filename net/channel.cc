#include "net/channel.h"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <functional>
#include <limits>
#include <optional>

#include "core/number.h"
#include "net/stages/stage_kit.h"

namespace waggle::net {

// ---------------------------------------------------------------------------
// Errors

namespace {

std::string format_spec_error(std::string_view spec, std::size_t column, std::size_t length,
                              const std::string& message) {
  std::string out = "bad channel spec: " + message + " at column " + std::to_string(column);
  out += "\n  ";
  out += spec;
  out += "\n  ";
  out += std::string(column - 1, ' ');
  out += std::string(length, '^');
  return out;
}

}  // namespace

ChannelSpecError::ChannelSpecError(std::string_view spec, std::size_t column, std::size_t length,
                                   const std::string& message)
    : std::invalid_argument(format_spec_error(spec, std::max<std::size_t>(column, 1),
                                              std::max<std::size_t>(length, 1), message)),
      spec_(spec),
      column_(std::max<std::size_t>(column, 1)),
      length_(std::max<std::size_t>(length, 1)),
      message_(message) {}

// ---------------------------------------------------------------------------
// Stage defaults

double Stage::reach_m() const { return std::numeric_limits<double>::infinity(); }
void Stage::add_link(std::size_t /*link*/, core::Rng /*rng*/) {}

// Helpers shared by the stages (net/stages/stage_kit.h).

core::Time add_latency(core::Time latency, core::Time d) {
  std::int64_t sum = 0;
  if (__builtin_add_overflow(latency.count_ns(), d.count_ns(), &sum) ||
      sum > kMaxLatency.count_ns()) {
    return kMaxLatency;
  }
  return core::Time::ns(sum);
}

core::Time drawn_delay(double ns) {
  constexpr auto kMax_ns = static_cast<double>(kMaxLatency.count_ns());
  if (!(ns < kMax_ns)) return kMaxLatency;
  if (!(ns > 0.0)) return core::Time{};
  return core::Time::ns(std::llround(ns));
}

// ---------------------------------------------------------------------------
// Link table: (sender, receiver) -> dense index, open addressing, linear probing.

struct Channel::LinkTable {
  static constexpr std::uint64_t kEmpty = UINT64_MAX;
  std::vector<std::uint64_t> keys;
  std::vector<std::uint32_t> values;
  std::size_t count = 0;
  std::size_t mask = 0;

  LinkTable() { rehash(64); }

  void rehash(std::size_t capacity) {
    std::vector<std::uint64_t> old_keys = std::move(keys);
    std::vector<std::uint32_t> old_values = std::move(values);
    keys.assign(capacity, kEmpty);
    values.assign(capacity, 0);
    mask = capacity - 1;
    for (std::size_t i = 0; i < old_keys.size(); ++i) {
      if (old_keys[i] != kEmpty) place(old_keys[i], old_values[i]);
    }
  }
  void place(std::uint64_t key, std::uint32_t value) {
    std::size_t i = core::mix64(key) & mask;
    while (keys[i] != kEmpty) i = (i + 1) & mask;
    keys[i] = key;
    values[i] = value;
  }
  // Returns (index, inserted).
  std::pair<std::uint32_t, bool> find_or_add(std::uint64_t key) {
    std::size_t i = core::mix64(key) & mask;
    while (keys[i] != kEmpty) {
      if (keys[i] == key) return {values[i], false};
      i = (i + 1) & mask;
    }
    const auto index = static_cast<std::uint32_t>(count++);
    keys[i] = key;
    values[i] = index;
    if (2 * count > keys.size()) rehash(2 * keys.size());
    return {index, true};
  }
  void clear() {
    std::fill(keys.begin(), keys.end(), kEmpty);
    count = 0;
  }
};

Channel::Channel(std::vector<std::unique_ptr<Stage>> stages)
    : stages_(std::move(stages)), links_(std::make_unique<LinkTable>()) {
  if (stages_.empty() || stages_.size() > 255) {
    throw std::invalid_argument("a channel needs 1 to 255 stages, got " +
                                std::to_string(stages_.size()));
  }
  reach_m_ = std::numeric_limits<double>::infinity();
  deterministic_ = true;
  bool fixed_or_geometric = true;
  std::vector<std::pair<std::string, int>> seen;
  for (std::size_t i = 0; i < stages_.size(); ++i) {
    Stage& s = *stages_[i];
    reach_m_ = std::min(reach_m_, s.reach_m());
    if (s.fixed()) {
      constant_latency_ = add_latency(constant_latency_, s.fixed_latency());
    } else {
      deterministic_ = false;
      if (s.geometric() && !s.stateful() && !(s.airtime() > core::Time{})) {
        geometric_stages_.push_back(static_cast<std::uint8_t>(i));
      } else {
        fixed_or_geometric = false;
      }
    }
    if (s.airtime() > core::Time{}) airtime_ = s.airtime();
    uses_layout_ = uses_layout_ || s.uses_layout();
    if (s.stateful()) {
      int k = 0;
      for (auto& [name, n] : seen) {
        if (name == s.name()) k = ++n;
      }
      if (k == 0) seen.emplace_back(std::string(s.name()), 0);
      stateful_stages_.push_back(&s);
      stateful_index_.push_back(static_cast<std::uint8_t>(i));
      stream_names_.push_back("net.channel." + std::string(s.name()) + "." + std::to_string(k));
    }
  }
  geometric_ = fixed_or_geometric && !geometric_stages_.empty();
}

Channel::~Channel() = default;

void Channel::reset(std::uint64_t run_seed) {
  run_seed_ = run_seed;
  links_->clear();
}

std::size_t Channel::link_count() const { return links_->count; }

void Channel::evaluate(const LinkInput& in, Verdict& v) {
  std::size_t link = 0;
  if (!stateful_stages_.empty()) {
    const std::uint64_t key = (static_cast<std::uint64_t>(in.sender) << 32) | in.receiver;
    const auto [index, inserted] = links_->find_or_add(key);
    link = index;
    if (inserted) {
      for (std::size_t j = 0; j < stateful_stages_.size(); ++j) {
        stateful_stages_[j]->add_link(
            link, core::Rng(run_seed_, stream_names_[j], in.sender, in.receiver));
      }
    }
  }
  const std::size_t n = stages_.size();
  for (std::size_t i = 0; i < n; ++i) stages_[i]->apply(in, link, static_cast<std::uint8_t>(i), v);
}

void Stage::block_links(const LinkInput&, std::span<const NodeId>, std::uint8_t, std::span<std::uint8_t>) {}

void Channel::block_links(const LinkInput& cast, std::span<const NodeId> receivers, std::span<std::uint8_t> cause) {
  std::fill(cause.begin(), cause.end(), Stage::kKept);
  for (const std::uint8_t i : geometric_stages_) stages_[i]->block_links(cast, receivers, i, cause);
}

std::string Channel::describe() const {
  std::string out;
  for (std::size_t i = 0; i < stages_.size(); ++i) {
    if (i > 0) out += " | ";
    out += stages_[i]->describe();
  }
  return out;
}

}  // namespace waggle::net
