#pragma once
// The recording format: what `waggle run --record FILE` writes and
// `waggle view` reads. This comment is the specification: a reader written
// from it alone decodes a recording (tests/experiment/read_recording.py is
// one, in Python's standard library; the viewer's is src/view/page/viewer.js).
// Every number is little-endian; f32 is IEEE-754 binary32; i64/u64 are
// two's complement / unsigned 64-bit.
//
// File layout
//   offset 0   8 bytes  magic "WAGGLREC"
//          8   u32      format version (kRecordingVersion, 1)
//         12   u32      header length H (at most kMaxHeaderBytes, 1 MiB)
//         16   H bytes  header: one JSON object in UTF-8 (below)
//   then frames, back to back to the end of the file:
//              u32 L    payload length (at most kMaxRecordFrameBytes, 64 MiB)
//              u8       frame type
//              L bytes  payload
//
// A type with bit 7 set (type | kCompressed, 0x80) holds a compressed
// payload: its L bytes are a u32 raw length R (counted in L), then L - 4
// bytes of the raw payload compressed in the zlib format (RFC 1950; a
// browser's DecompressionStream("deflate") reads it), inflating to exactly R
// bytes. The frame type is then type & 0x7f. The writer compresses tick
// frames only; a reader accepts any type compressed or not.
//
// Header (JSON; a reader ignores keys it does not know)
//   format "waggle-recording", version 1, waggle (the writer's version),
//   seed (a decimal string: the run's seed is 64-bit), ticks (the run's
//   length), tick_ms (simulated ms per tick), record_every (ticks between
//   tick frames), resolve_ticks (how many ticks a tick frame is held for
//   its links' verdicts, below), belief_robots (the robots whose beliefs are
//   recorded, in the order asked; [] for none), belief_robot (the first of
//   them, -1 for none: what readers of one robot's beliefs read),
//   controller,
//   arena {width_m, height_m, cell_m, cols, rows, nest {x_m, y_m, width_m,
//   height_m} (its centre and size), distribution, source {x0_m, x1_m, y0_m,
//   y1_m}, blocks (block ids are 1..blocks)},
//   robots {count (robot ids are 0..count-1), radius_m, los_cells,
//   max_speed_mps (the speed set for carrying and steering to a block),
//   explore_speed_mps (for the random walk)},
//   memory {rho, forget_below}, channel {spec, range_m},
//   stages (the channel's stage labels, in pipeline order; [] without a
//   radio), states (robot state names by code), verdicts (link verdict
//   names by code 0..8), verdict_lost_base (16), belief_states ["unknown",
//   "empty", "has_block"], series_fields (a sample frame's value names).
//
// Coordinates are metres, x right and y up from the arena's lower-left
// corner; headings are radians counter-clockwise from +x. A cell index is
// row-major from the lower-left: cell = y * cols + x for column x in
// 0..cols-1 (x_m / cell_m) and row y in 0..rows-1 (y_m / cell_m).
//
// Frame types (payloads, fields in order)
//   1 tick   i64 T (ticks done), u64 blocks delivered (B), u64 inaccuracies
//            (I), u32 robots (= robots.count), then per robot id in order
//            {f32 x, f32 y, f32 heading, u8 state (a code into "states"),
//            u8 carried block id (0: none)}, u16 blocks (= arena.blocks),
//            then per block id 1..n {i32 cell, -1 while carried (a
//            delivered block is put back on a cell)}, u32 broadcasts, then
//            per broadcast:
//              u32 sender (a robot id), i64 sent_ns (simulated send time),
//              u8 frame length (at most 32), that many bytes (the frame
//              sent), u32 travelling (links whose verdict was not known when
//              the frame was written: their receivers are not listed),
//              u32 n (links listed), then, when n > 0:
//                u8 receiver form, and
//                  form 0: a bitmask of ceil(robots / 8) bytes, bit (r % 8)
//                          of byte r / 8 set for each receiver r (no
//                          receiver twice, no bit set beyond the robots);
//                  form 1: n LEB128 unsigned numbers (7 bits a byte, low
//                          first, bit 7 set on every byte but the last),
//                          each the receiver's id minus the previous link's
//                          (the first: the id itself);
//                receivers ascend (form 1 may repeat one: a duplicated
//                copy), and link i is the i-th receiver;
//                u8 p (1..255), a palette of p {u8 verdict, u8 flags}
//                pairs, then n indexes into it of b bits each, b = 0 for
//                p = 1, 1 for p = 2, 2 for p <= 4, 4 for p <= 16, else 8,
//                packed from bit 0 of the first byte upwards (index i at bit
//                i * b, never straddling a byte), ceil(n * b / 8) bytes.
//              A verdict is a code of RecordVerdict: 0..8 name "verdicts",
//              16 + k is "lost by stage k" (header "stages"[k]). Flags: bit
//              0 the frame arrived (or travels) corrupted, bit 1 it is the
//              duplicate copy, bit 2 it was still in flight when the run
//              ended (verdict 0; it never arrived).
//   2 belief i64 T, u32 robot, u8 keyframe (1: the whole belief, 0: the
//            cells changed since the previous belief frame of this robot),
//            u32 n, per cell {u32 cell, u8 state, u8 block id (0: none),
//            f32 tau at T}. State 0 unknown, 1 empty, 2 has a block (the
//            packet's CellState codes 1, 2, 3 less one). A keyframe lists
//            every cell that is not unknown (the others are unknown); a
//            change lists a cell whose state or block changed, or whose tau
//            differs from the decayed value below (state 0: forgotten).
//            Each robot of belief_robots has one belief frame each tick
//            frame, in belief_robots' order after it; each robot's frames
//            stand alone (its keyframes and changes are its own).
//            Between frames a cell's tau decays by (1 - memory.rho) per
//            tick: at tick t >= T it is tau * (1 - rho)^(t - T). A robot's
//            first belief frame is a keyframe, and every 100th one after.
//   3 sample i64 T, u32 n, n x u64: series.csv's counters at T in the
//            header's "series_fields" order
//   4 end    u64 blocks, u64 inaccuracies, u64 run hash, i64 ticks: written
//            last; a file without it was cut short.
//   5 nodes  i64 T, u32 n, n x {u32 node id, f32 x, f32 y}: the external
//            nodes on the air after T ticks (programs that joined waggle
//            emulate over UDP; their ids follow the robots', so id >=
//            robots.count), in id order. Written after the tick frame at T,
//            before T's belief frames, when there is at least one; a
//            tick frame without a nodes frame of its T has none. Their
//            broadcasts, and the robots' links to them, are not recorded.
//
// Order and meaning
//   A reader meeting a frame type it does not know may skip it (L says how
//   long it is); waggle's reader refuses it.
//   Tick frames come at T = 0, record_every, 2 * record_every, ... up to
//   the run's last tick, strictly increasing. A tick frame at T describes
//   the world after T ticks (robots moved, blocks delivered; T = 0 is the
//   start) and the broadcasts sent during tick T - 1. Those broadcasts'
//   links were decided with the positions at tick T - 1's start (the
//   positions the frame at T - 1 shows, when recorded), before that tick's
//   motion (run.mode = sync, the default; under async, where each robot
//   stood when it last finished a tick). Its counters equal series.csv's row at T when T is a sample
//   tick. Belief and sample frames follow the tick frame of their tick;
//   no frame's T is less than the one before it.
//   A tick frame is written once each of its links has a final verdict
//   (lost, collided, or read by its receiver) or resolve_ticks ticks after
//   T, whichever is first; links still in flight then are counted in
//   "travelling", links delivered and not yet read are listed as 0
//   ("pending").
//   At the run's end every frame still held is written, the last tick's
//   included: a link delivered and not read is listed as 0; a link still in
//   flight (the last tick's sends, under a channel's latency, arrive after
//   the run's last tick) is listed as 0 with flag bit 2, its receiver the
//   one the medium was carrying it to. So a frame written at the end has
//   travelling 0, and its links are every link its broadcasts were offered
//   (counted in summary.json's medium.in_flight when in flight).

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

enum class RecordFrameType : std::uint8_t { kTick = 1, kBelief = 2, kSample = 3, kEnd = 4, kNodes = 5 };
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
// A recorded link's flag beside net::kLinkCorrupted (1) and kLinkDuplicate
// (2): the frame was still in flight when the run ended (verdict pending).
inline constexpr std::uint8_t kLinkInFlightAtEnd = 4;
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
  std::uint8_t flags = 0;  // net::kLinkCorrupted | net::kLinkDuplicate | kLinkInFlightAtEnd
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
struct RecordedNode {  // an external node (waggle emulate)
  std::uint32_t id = 0;
  float x = 0, y = 0;
};
struct NodesFrame {
  std::int64_t tick = 0;
  std::vector<RecordedNode> nodes;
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
  static void nodes(std::string& out, const NodesFrame& f);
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
  std::vector<NodesFrame> nodes;
  EndFrame end;
};
Recording read_recording(std::span<const std::uint8_t> bytes);
Recording read_recording_file(const std::string& path);

}  // namespace waggle::experiment
