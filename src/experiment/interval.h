#pragma once
// The metrics of one sampled interval of a run: what series.csv, the
// recording's sample frames and a run's journal entry hold per interval.

#include <cstdint>
#include <iterator>

#include "core/fields.h"

namespace waggle::experiment {

// One row per sampled interval; cum_* are totals since the start, the rest are
// counts within the interval.
struct IntervalRow {
  std::int64_t tick = 0;  // ticks done at the end of the interval
  std::uint64_t cum_blocks = 0;
  std::uint64_t int_blocks = 0;
  std::uint64_t cum_inaccuracies = 0;
  std::uint64_t int_inaccuracies = 0;
  std::uint64_t sent = 0;               // robots' packets handed to the radio
  std::uint64_t nothing_to_send = 0;
  std::uint64_t delivered = 0;          // frames the medium appended to inboxes
  std::uint64_t lost_or_collided = 0;   // frames lost by stages or collisions (CSV column "lost")
  std::uint64_t discarded_receive = 0;  // frames dropped by a failed receive draw
  std::uint64_t integrated = 0;
  std::uint64_t rejected_stale = 0;
  std::uint64_t rejected_malformed = 0;
  std::uint64_t rejected_min_tau = 0;
  // Trip diagnostics (robots::TripCounters), not part of the outcome hash:
  // trips started and ended within the interval, and at its end the robots
  // heading for a block and the distinct cells they head for.
  std::uint64_t trips_from_sighting = 0;
  std::uint64_t trips_from_claim = 0;
  std::uint64_t trips_picked_up = 0;
  std::uint64_t trips_nothing_found = 0;
  std::uint64_t trips_abandoned = 0;
  std::uint64_t seekers = 0;
  std::uint64_t targets = 0;
};

// IntervalRow's counters (all but tick) as series.csv names them, in its
// column order (core/fields.h).
inline constexpr core::U64Field<IntervalRow> kIntervalRowFields[] = {
    {"cum_blocks", &IntervalRow::cum_blocks},
    {"int_blocks", &IntervalRow::int_blocks},
    {"cum_inaccuracies", &IntervalRow::cum_inaccuracies},
    {"int_inaccuracies", &IntervalRow::int_inaccuracies},
    {"int_sent", &IntervalRow::sent},
    {"int_nothing_to_send", &IntervalRow::nothing_to_send},
    {"int_delivered", &IntervalRow::delivered},
    {"int_lost", &IntervalRow::lost_or_collided},
    {"int_discarded_receive", &IntervalRow::discarded_receive},
    {"int_integrated", &IntervalRow::integrated},
    {"int_rejected_stale", &IntervalRow::rejected_stale},
    {"int_rejected_malformed", &IntervalRow::rejected_malformed},
    {"int_rejected_min_tau", &IntervalRow::rejected_min_tau},
    {"int_trips_from_sighting", &IntervalRow::trips_from_sighting, core::kNotHashed},
    {"int_trips_from_claim", &IntervalRow::trips_from_claim, core::kNotHashed},
    {"int_trips_picked_up", &IntervalRow::trips_picked_up, core::kNotHashed},
    {"int_trips_nothing_found", &IntervalRow::trips_nothing_found, core::kNotHashed},
    {"int_trips_abandoned", &IntervalRow::trips_abandoned, core::kNotHashed},
    {"seekers", &IntervalRow::seekers, core::kNotHashed},
    {"targets", &IntervalRow::targets, core::kNotHashed},
};
static_assert(sizeof(std::int64_t) + std::size(kIntervalRowFields) * sizeof(std::uint64_t) == sizeof(IntervalRow),
              "every IntervalRow counter is listed in kIntervalRowFields");

}  // namespace waggle::experiment
