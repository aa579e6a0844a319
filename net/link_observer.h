#pragma once
// LinkObserver: what a component outside the radio (a recorder, a viewer)
// sees of the medium, as it happens: every transmission and every link's
// final verdict, the same events the link trace (net/trace.h) writes, as
// values instead of text. Medium::observe_links() attaches one; with none
// attached (and no trace open) the medium pays one branch per event.

#include <cstdint>

#include "net/frame.h"
#include "net/radio_port.h"

namespace waggle::net {

enum class LinkFate : std::uint8_t { kDelivered, kLost, kCollided };

// Bits of LinkEvent::flags for a delivered frame.
inline constexpr std::uint8_t kLinkCorrupted = 1;  // its bytes were changed by a stage
inline constexpr std::uint8_t kLinkDuplicate = 2;  // the extra copy made by a duplicate stage

struct LinkEvent {
  std::int64_t sent_ns = 0;  // the broadcast's send time
  NodeId sender = 0;
  NodeId receiver = 0;
  LinkFate fate = LinkFate::kDelivered;
  std::uint8_t flags = 0;      // kDelivered: kLinkCorrupted | kLinkDuplicate
  std::uint32_t stage = 0;     // kLost: the stage's index in the pipeline (Channel::stage)
  std::int64_t latency_ns = -1;  // arrival - send; -1 for a lost frame
};

class LinkObserver {
 public:
  virtual ~LinkObserver() = default;
  // A broadcast handed to the channel (not a refused second send in a slot),
  // reported after its links were decided: `links` on_link() events will
  // follow or have already come (drops at the send), one per offered link
  // plus one per duplicate copy.
  virtual void on_send(std::int64_t sent_ns, NodeId sender, const Frame& frame, std::uint64_t links) = 0;
  // A link's verdict when it is final: a drop at the send, a delivery when
  // the frame is appended to the receiver's inbox (so a receiver's deliveries
  // come in its inbox's order), a collision when detected.
  virtual void on_link(const LinkEvent& event) = 0;
};

}  // namespace waggle::net
