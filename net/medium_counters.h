#pragma once
// What a medium counts: every broadcast and link by its fate, for results,
// summaries and series.

#include <cstdint>
#include <iterator>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "core/fields.h"

namespace waggle::net {

// Counts since the medium was made. Every offered link is, at any time,
// exactly one of delivered, lost (by a stage), collided or in flight (queued
// for delivery); duplicates add one more copy each, counted the same way. So
// whenever the counters are read (Medium::counters()):
//   offered + duplicated == delivered + lost + collided + in_flight,
// and in_flight is 0 once every delivery has run. A run that ends with frames
// still travelling has in_flight > 0: the share of frames the channel
// delivered is delivered / (offered + duplicated - in_flight), over the frames
// whose fate is decided.
struct MediumCounters {
  std::uint64_t sent = 0;               // broadcasts transmitted
  std::uint64_t refused_same_slot = 0;  // second sends in one slot (not transmitted)
  std::uint64_t offered = 0;            // links shorter than the reach, given to the channel
  std::uint64_t out_of_range = 0;       // per broadcast, the other nodes beyond the reach
  std::uint64_t delivered = 0;          // frames appended to an inbox
  std::uint64_t lost = 0;               // dropped by a stage (sum of lost_by_stage)
  std::uint64_t corrupted = 0;          // delivered frames (copies too) whose bytes changed
  std::uint64_t duplicated = 0;         // extra copies made by duplicate stages
  std::uint64_t collided = 0;           // frames lost to collisions (collide stage)
  std::uint64_t in_flight = 0;          // frames queued, not yet delivered or collided
  // One entry per stage in pipeline order: (label, frames it dropped). The
  // label is the stage name ("bernoulli"), "#k" appended for its k-th use
  // ("bernoulli#2"), so labels are unique.
  std::vector<std::pair<std::string, std::uint64_t>> lost_by_stage;

  // Frames dropped by every stage called `stage_name` (e.g. "bernoulli"),
  // all its uses together.
  std::uint64_t lost_by(std::string_view stage_name) const;
};

// Every plain MediumCounters field in the order files list them
// (core/fields.h); lost_by_stage is written beside them.
inline constexpr core::U64Field<MediumCounters> kMediumCounterFields[] = {
    {"sent", &MediumCounters::sent},
    {"refused_same_slot", &MediumCounters::refused_same_slot},
    {"offered", &MediumCounters::offered},
    {"out_of_range", &MediumCounters::out_of_range},
    {"delivered", &MediumCounters::delivered, core::kInRunsCsv},
    {"lost", &MediumCounters::lost, core::kInRunsCsv},
    {"corrupted", &MediumCounters::corrupted},
    {"duplicated", &MediumCounters::duplicated},
    {"collided", &MediumCounters::collided},
    {"in_flight", &MediumCounters::in_flight, core::kNotHashed},
};
static_assert(std::size(kMediumCounterFields) * sizeof(std::uint64_t) +
                      sizeof(MediumCounters::lost_by_stage) ==
                  sizeof(MediumCounters),
              "every counter beside lost_by_stage is listed in kMediumCounterFields");

}  // namespace waggle::net
