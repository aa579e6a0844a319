#pragma once
// RadioPort: what a robot holds of the radio. It sends at most one frame per
// tick slot and drains an inbox of frames the medium delivered. It knows
// nothing of the channel; the medium decides who hears what, when, and how.

#include <cstdint>
#include <vector>

#include "core/time.h"
#include "net/frame.h"

namespace waggle::net {

using NodeId = std::uint32_t;

class Medium;

// A frame as it arrived: the bytes may have been corrupted by the channel, so
// receivers must decode and validate them.
struct Received {
  Frame bytes{};
  bool corrupted = false;  // the channel changed the bytes (robots never read this)
  std::uint32_t sender = 0;  // the node that sent it (robots never read this either)
  core::Time arrived;
};

enum class SendStatus : std::uint8_t {
  kSent,              // handed to the medium (which may still lose it)
  kRefusedSameSlot,   // a second send within one tick slot; counted, not sent
};

class RadioPort {
 public:
  RadioPort(Medium& medium, NodeId id) : medium_(&medium), id_(id) {}

  NodeId id() const { return id_; }

  // Broadcasts `frame` to every node the channel lets hear it.
  SendStatus send(const Frame& frame);

  // Decides ahead which nodes a send now reaches (Medium::prepare): a send
  // later in the same tick gives the same result, faster.
  void prepare_send();

  // Frames delivered since the last clear_inbox(), in order of arrival.
  const std::vector<Received>& inbox() const { return inbox_; }
  void clear_inbox() { inbox_.clear(); }

 private:
  friend class Medium;
  Medium* medium_;
  NodeId id_;
  std::int64_t last_send_slot_ = INT64_MIN;
  std::vector<Received> inbox_;
  // Medium::prepare's answer: at a time and layout version, the nodes reached
  // and the stage that dropped each link it dropped.
  std::int64_t prepared_at_ns_ = INT64_MIN;
  std::uint64_t prepared_version_ = 0;
  std::uint64_t prepared_offered_ = 0;
  std::vector<NodeId> prepared_to_;
  std::vector<std::uint8_t> prepared_lost_;
};

}  // namespace waggle::net
