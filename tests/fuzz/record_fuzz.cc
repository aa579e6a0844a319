// Fuzz target: the recording reader (experiment/recording.h), what
// `waggle view` runs on any file it is given.
//
// read_recording() must return or throw RecordingError, never crash, read
// outside the input or allocate without bound (frame sizes are checked
// before anything is reserved). A recording it accepts must survive being
// written again with FrameEncoder (uncompressed) and read back the same.

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <span>
#include <string>
#include <vector>

#include "experiment/recording.h"

namespace {

void check(bool ok, const char* what) {
  if (!ok) {
    __builtin_printf("recording invariant violated: %s\n", what);
    std::abort();
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace waggle::experiment;
  Recording r;
  try {
    r = read_recording(std::span<const std::uint8_t>(data, size));
  } catch (const RecordingError&) {
    return 0;
  }
  // Written again in file order: ticks, beliefs and samples interleaved by tick.
  std::string out = FrameEncoder::file_start(r.header_json);
  std::size_t b = 0, s = 0;
  const auto flush_until = [&](std::int64_t tick, bool inclusive) {
    while (b < r.beliefs.size() && (inclusive ? r.beliefs[b].tick <= tick : r.beliefs[b].tick < tick))
      FrameEncoder::belief(out, r.beliefs[b++]);
    while (s < r.samples.size() && (inclusive ? r.samples[s].tick <= tick : r.samples[s].tick < tick))
      FrameEncoder::sample(out, r.samples[s++]);
  };
  for (const TickFrame& t : r.ticks) {
    flush_until(t.tick, false);
    FrameEncoder::tick(out, t, false);
  }
  flush_until(INT64_MAX, true);
  FrameEncoder::end(out, r.end);
  Recording again;
  try {
    again =
        read_recording(std::span<const std::uint8_t>(reinterpret_cast<const std::uint8_t*>(out.data()), out.size()));
  } catch (const RecordingError& e) {
    __builtin_printf("%s\n", e.what());
    check(false, "an accepted recording, written again, is refused");
  }
  check(again.ticks.size() == r.ticks.size(), "tick frames");
  check(again.beliefs.size() == r.beliefs.size(), "belief frames");
  check(again.samples.size() == r.samples.size(), "sample frames");
  for (std::size_t i = 0; i < r.ticks.size(); ++i) {
    check(again.ticks[i].tick == r.ticks[i].tick && again.ticks[i].blocks == r.ticks[i].blocks, "a tick frame");
    check(again.ticks[i].broadcasts.size() == r.ticks[i].broadcasts.size(), "broadcasts");
    for (std::size_t k = 0; k < r.ticks[i].broadcasts.size(); ++k) {
      const auto& x = r.ticks[i].broadcasts[k];
      const auto& y = again.ticks[i].broadcasts[k];
      check(x.links.size() == y.links.size() && x.bytes == y.bytes && x.travelling == y.travelling, "a broadcast");
      // The writer sorts a broadcast's links; compare them as sets.
      const auto key = [](const RecordedLink& l) {
        return std::uint64_t{l.receiver} << 16 | std::uint64_t{l.verdict} << 8 | l.flags;
      };
      std::vector<std::uint64_t> kx, ky;
      for (const auto& l : x.links) kx.push_back(key(l));
      for (const auto& l : y.links) ky.push_back(key(l));
      std::sort(kx.begin(), kx.end());
      std::sort(ky.begin(), ky.end());
      check(kx == ky, "a broadcast's links");
    }
  }
  check(again.end.hash == r.end.hash, "the end frame");
  return 0;
}
