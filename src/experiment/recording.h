#pragma once
// The recording format: what `waggle run --record FILE` writes and
// `waggle view` reads. A file is a header and a sequence of frames, all
// little-endian, readable without waggle (this comment is the specification;
// the viewer's reader is src/view/page/viewer.js).
//
//   offset 0   8 bytes  magic "WAGGLREC"
//          8   u32      format version (kRecordingVersion)
//         12   u32      header length H (<= kMaxHeaderBytes)
//         16   H bytes  header: one JSON object (arena, robots, channel
//                       stages, code tables, record_every, ...)
//   then frames:  u32 payload length L (<= kMaxFrameBytes), u8 type, L bytes
//
// A type with bit 7 set (type | kCompressed) holds a compressed payload: u32
// raw length, then the raw payload compressed in the zlib format (RFC 1950;
// a browser's DecompressionStream("deflate") reads it). The writer
// compresses tick frames.
//
// Frame types (payloads):
//   kTick    i64 ticks done, u64 blocks delivered, u64 inaccuracies,
//            u32 robots, per robot {f32 x, f32 y, f32 heading, u8 state,
//            u8 carried block id}, u16 blocks, per block id 1..n {i32 cell, -1
//            while carried}, u32 broadcasts, per broadcast {u32 sender,
//            i64 sent ns, u8 frame length, bytes, u32 links still
//            travelling (not listed: their receivers are not known yet),
//            u32 links, per link {u32 receiver, u8 verdict, u8 flags}}
//   kBelief  i64 ticks done, u32 robot, u8 keyframe (1: the whole belief,
//            0: the cells changed since the previous belief frame), u32 cells,
//            per cell {u32 cell, u8 state (0 unknown, 1 empty, 2 block),
//            u8 block id, f32 tau at this tick}; a keyframe lists the cells
//            that are not unknown. Between frames tau decays by (1 - rho)
//            per tick (header memory.rho).
//   kSample  i64 ticks done, u32 n, n x u64: series.csv's counters in the
//            header's "series_fields" order
//   kEnd     u64 blocks, u64 inaccuracies, u64 run hash, i64 ticks: written
//            last; a file without it was cut short.
//
// A tick frame at T describes the world after T ticks (robots moved, blocks
// delivered) and the broadcasts sent during tick T - 1; T = 0 is the start.
// Its counters equal series.csv's row at T when T is a sample tick.

#include <cstdint>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace waggle::experiment {

inline constexpr char kRecordingMagic[8] = {'W', 'A', 'G', 'G', 'L', 'R', 'E', 'C'};
inline constexpr std::uint32_t kRecordingVersion = 1;
inline constexpr std::uint32_t kMaxHeaderBytes = 1u << 20;
inline constexpr std::uint32_t kMaxRecordFrameBytes = 64u << 20;

enum class RecordFrameType : std::uint8_t { kTick = 1, kBelief = 2, kSample = 3, kEnd = 4 };
inline constexpr std::uint8_t kCompressed = 0x80;

// A link's verdict as recorded: the medium's (lost, collided) or, for a
// delivered frame, what the receiver did with it.
enum RecordVerdict : std::uint8_t {
  kVerdictPending = 0,     // still travelling, or delivered and not yet read, when the frame was written
  kVerdictIntegrated = 1,
  kVerdictStale = 2,
  kVerdictMalformed = 3,
  kVerdictMinTau = 4,
  kVerdictState = 5,       // rejected by the accept rule's state test
  kVerdictDiscarded = 6,   // delivered, thrown away by the receive draw (beta_receive)
  kVerdictCollided = 7,
  kVerdictFiltered = 8,    // refused by the controller's own filter (admits())
  kVerdictLostBase = 16,   // 16 + k: lost by the pipeline's stage k (header "stages")
};
// The names the header's "verdicts" table gives codes 0..8.
inline constexpr const char* kRecordVerdictNames[] = {"pending", "integrated", "stale",    "malformed", "min_tau",
                                                      "state",   "discarded",  "collided", "filtered"};
// The names of the robot state codes (robots::ForagerState's order).
inline constexpr const char* kRecordStateNames[] = {"explore", "to_block", "pickup_wait",
                                                    "to_nest", "in_nest",  "drop_wait"};

struct RecordingError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

struct RecordedRobot {
  float x = 0, y = 0, heading = 0;
  std::uint8_t state = 0;
  std::uint8_t carrying = 0;
};
struct RecordedLink {
  std::uint32_t receiver = 0;
  std::uint8_t verdict = 0;
  std::uint8_t flags = 0;  // net::kLinkCorrupted | net::kLinkDuplicate
};
struct RecordedBroadcast {
  std::uint32_t sender = 0;
  std::int64_t sent_ns = 0;
  std::vector<std::uint8_t> bytes;
  std::uint32_t travelling = 0;  // links still in flight when the frame was written
  std::vector<RecordedLink> links;
};
struct TickFrame {
  std::int64_t tick = 0;
  std::uint64_t blocks = 0;
  std::uint64_t inaccuracies = 0;
  std::vector<RecordedRobot> robots;
  std::vector<std::int32_t> block_cells;  // [id - 1]
  std::vector<RecordedBroadcast> broadcasts;
};
struct BeliefCell {
  std::uint32_t cell = 0;
  std::uint8_t state = 0;  // 0 unknown, 1 empty, 2 has a block
  std::uint8_t block = 0;
  float tau = 0;
};
struct BeliefFrame {
  std::int64_t tick = 0;
  std::uint32_t robot = 0;
  bool keyframe = false;
  std::vector<BeliefCell> cells;
};
struct SampleFrame {
  std::int64_t tick = 0;
  std::vector<std::uint64_t> values;
};
struct EndFrame {
  std::uint64_t blocks = 0, inaccuracies = 0, hash = 0;
  std::int64_t ticks = 0;
};

// Appends frames to a byte buffer.
class FrameEncoder {
 public:
  // `compress`: zlib-compress the payload (type | kCompressed).
  static void tick(std::string& out, const TickFrame& f, bool compress = false);
  static void belief(std::string& out, const BeliefFrame& f);
  static void sample(std::string& out, const SampleFrame& f);
  static void end(std::string& out, const EndFrame& f);
  // The file's first bytes: magic, version, header.
  static std::string file_start(std::string_view header_json);
};

// A whole recording read and checked. Throws RecordingError naming the byte
// offset and what is wrong: bad magic, another version, a header that is not
// a JSON object, a frame that runs past the end, an unknown frame type,
// counts that disagree with a frame's length or with the header (robots,
// blocks, cells), a verdict code or state outside its table, ticks out of
// order, or no end frame.
struct Recording {
  std::uint32_t version = 0;
  std::string header_json;
  // From the header, checked: robots, blocks, cells (columns x rows).
  std::uint32_t robots = 0, blocks = 0, cols = 0, rows = 0, stages = 0;
  std::vector<TickFrame> ticks;
  std::vector<BeliefFrame> beliefs;
  std::vector<SampleFrame> samples;
  EndFrame end;
};
Recording read_recording(std::span<const std::uint8_t> bytes);
Recording read_recording_file(const std::string& path);

}  // namespace waggle::experiment
