#include "net/medium_counters.h"

namespace waggle::net {

std::uint64_t MediumCounters::lost_by(std::string_view stage_name) const {
  std::uint64_t n = 0;
  for (const auto& [label, count] : lost_by_stage) {
    const std::string_view l(label);
    if (l == stage_name ||
        (l.size() > stage_name.size() && l.substr(0, stage_name.size()) == stage_name &&
         l[stage_name.size()] == '#')) {
      n += count;
    }
  }
  return n;
}

}  // namespace waggle::net
