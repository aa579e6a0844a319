// The recording format's writer (FrameEncoder) and reader (read_recording),
// kept in one file on purpose, over 400 lines: every frame type is encoded
// and decoded side by side, so a change to the format (recording.h) is made
// in one place and the round-trip tests cover both halves.

#include "experiment/recording.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>
#include <functional>
#include <fstream>
#include <iterator>

#include <nlohmann/json.hpp>
#include <zlib.h>

static_assert(std::endian::native == std::endian::little, "the recording format is little-endian");

namespace waggle::experiment {
namespace {

template <class T>
void put(std::string& out, T v) {
  char b[sizeof(T)];
  std::memcpy(b, &v, sizeof(T));
  out.append(b, sizeof(T));
}

void put_varint(std::string& out, std::uint64_t v) {
  while (v >= 0x80) {
    out.push_back(static_cast<char>((v & 0x7f) | 0x80));
    v >>= 7;
  }
  out.push_back(static_cast<char>(v));
}

int bits_for(std::size_t palette) {
  return palette <= 1 ? 0 : palette <= 2 ? 1 : palette <= 4 ? 2 : palette <= 16 ? 4 : 8;
}

// A broadcast's links, sorted by receiver: u32 n, then (n > 0) the receivers
// as a bitmask over the robots (form 0: no receiver twice) or as LEB128
// deltas (form 1), whichever is shorter; then a palette of the distinct
// (verdict, flags) pairs and each link's palette index in 0/1/2/4/8 bits.
void put_links(std::string& out, std::vector<RecordedLink> links, std::size_t robots) {
  std::sort(links.begin(), links.end(), [](const RecordedLink& a, const RecordedLink& b) {
    return a.receiver != b.receiver ? a.receiver < b.receiver
                                    : (a.verdict != b.verdict ? a.verdict < b.verdict : a.flags < b.flags);
  });
  put<std::uint32_t>(out, static_cast<std::uint32_t>(links.size()));
  if (links.empty()) return;
  std::string list;
  bool repeats = false;
  std::uint32_t prev = 0;
  for (const RecordedLink& l : links) {
    repeats |= &l != &links.front() && l.receiver == prev;
    put_varint(list, l.receiver - (&l == &links.front() ? 0 : prev));
    prev = l.receiver;
  }
  const std::size_t mask_bytes = (robots + 7) / 8;
  if (!repeats && mask_bytes <= list.size()) {
    put<std::uint8_t>(out, 0);
    std::string mask(mask_bytes, '\0');
    for (const RecordedLink& l : links)
      mask[l.receiver / 8] = static_cast<char>(mask[l.receiver / 8] | (1 << (l.receiver % 8)));
    out += mask;
  } else {
    put<std::uint8_t>(out, 1);
    out += list;
  }
  std::vector<std::uint16_t> palette;
  std::vector<std::uint8_t> index(links.size());
  for (std::size_t i = 0; i < links.size(); ++i) {
    const auto key = static_cast<std::uint16_t>(links[i].verdict << 8 | links[i].flags);
    auto it = std::find(palette.begin(), palette.end(), key);
    if (it == palette.end()) it = palette.insert(palette.end(), key);
    index[i] = static_cast<std::uint8_t>(it - palette.begin());
  }
  put<std::uint8_t>(out, static_cast<std::uint8_t>(palette.size()));
  for (std::uint16_t k : palette) {
    put<std::uint8_t>(out, static_cast<std::uint8_t>(k >> 8));
    put<std::uint8_t>(out, static_cast<std::uint8_t>(k & 0xff));
  }
  const int bits = bits_for(palette.size());
  if (bits == 0) return;
  std::string packed((links.size() * static_cast<std::size_t>(bits) + 7) / 8, '\0');
  for (std::size_t i = 0; i < links.size(); ++i) {
    const std::size_t bit = i * static_cast<std::size_t>(bits);
    packed[bit / 8] = static_cast<char>(packed[bit / 8] | (index[i] << (bit % 8)));
  }
  out += packed;
}

// Reserves the frame's length and type; finish() fills the length in.
std::size_t begin_frame(std::string& out, RecordFrameType type) {
  const std::size_t at = out.size();
  put<std::uint32_t>(out, 0);
  put<std::uint8_t>(out, static_cast<std::uint8_t>(type));
  return at;
}
void finish_frame(std::string& out, std::size_t at) {
  const auto len = static_cast<std::uint32_t>(out.size() - at - 5);
  std::memcpy(out.data() + at, &len, sizeof len);
}

class Cursor {
 public:
  Cursor(std::span<const std::uint8_t> b, std::size_t base) : b_(b), base_(base) {}
  template <class T>
  T get(const char* what) {
    need(sizeof(T), what);
    T v;
    std::memcpy(&v, b_.data() + at_, sizeof(T));
    at_ += sizeof(T);
    return v;
  }
  std::span<const std::uint8_t> bytes(std::size_t n, const char* what) {
    need(n, what);
    auto s = b_.subspan(at_, n);
    at_ += n;
    return s;
  }
  // Fails unless `n` items of `item_bytes` each fit in what is left.
  void need_items(std::uint64_t n, std::size_t item_bytes, const char* what) {
    if (n > (b_.size() - at_) / item_bytes)
      fail(std::string(what) + ": " + std::to_string(n) + " do not fit in the frame");
  }
  std::uint64_t varint(const char* what) {
    std::uint64_t v = 0;
    for (int shift = 0; shift < 64; shift += 7) {
      const auto byte = get<std::uint8_t>(what);
      v |= std::uint64_t{byte & 0x7fu} << shift;
      if ((byte & 0x80) == 0) return v;
    }
    fail(std::string(what) + ": a number longer than 64 bits");
  }
  std::size_t left() const { return b_.size() - at_; }
  std::size_t offset() const { return base_ + at_; }
  [[noreturn]] void fail(const std::string& why) const {
    throw RecordingError("recording: byte " + std::to_string(offset()) + ": " + why);
  }

 private:
  void need(std::size_t n, const char* what) {
    if (n > b_.size() - at_) fail(std::string("frame ends inside ") + what);
  }
  std::span<const std::uint8_t> b_;
  std::size_t base_;
  std::size_t at_ = 0;
};

std::uint32_t header_uint(const nlohmann::json& h, const char* section, const char* key, std::uint64_t max) {
  const nlohmann::json* v = &h;
  if (section != nullptr) {
    if (!h.contains(section) || !h[section].is_object())
      throw RecordingError(std::string("recording: header has no \"") + section + "\" object");
    v = &h[section];
  }
  if (!v->contains(key) || !(*v)[key].is_number_unsigned() || (*v)[key].get<std::uint64_t>() > max) {
    throw RecordingError(std::string("recording: header ") + (section ? std::string(section) + "." : "") + key +
                         " is missing or not a whole number in 0.." + std::to_string(max));
  }
  return static_cast<std::uint32_t>((*v)[key].get<std::uint64_t>());
}

std::vector<RecordedLink> get_links(Cursor& c, std::uint32_t robots, std::uint32_t stages) {
  const auto n = c.get<std::uint32_t>("link count");
  std::vector<RecordedLink> links;
  if (n == 0) return links;
  if (n > c.left() * 8) c.fail("links: " + std::to_string(n) + " do not fit in the frame");
  const auto form = c.get<std::uint8_t>("receiver form");
  if (form == 0) {
    const auto mask = c.bytes((std::size_t{robots} + 7) / 8, "receiver mask");
    for (std::uint32_t r = 0; r < robots; ++r) {
      if ((mask[r / 8] >> (r % 8)) & 1) links.push_back(RecordedLink{r, 0, 0});
    }
    if (links.size() != n)
      c.fail("the receiver mask holds " + std::to_string(links.size()) + " receivers, not " + std::to_string(n));
    for (std::uint32_t r = robots; r < ((robots + 7) / 8) * 8; ++r) {
      if ((mask[r / 8] >> (r % 8)) & 1) c.fail("the receiver mask names robot " + std::to_string(r));
    }
  } else if (form == 1) {
    std::uint64_t r = 0;
    links.reserve(n);
    for (std::uint32_t i = 0; i < n; ++i) {
      r += c.varint("receiver");
      if (r >= robots) c.fail("link receiver " + std::to_string(r) + " is not a robot");
      links.push_back(RecordedLink{static_cast<std::uint32_t>(r), 0, 0});
    }
  } else {
    c.fail("receiver form " + std::to_string(form));
  }
  const auto p = c.get<std::uint8_t>("palette size");
  if (p == 0) c.fail("an empty verdict palette");
  std::vector<std::pair<std::uint8_t, std::uint8_t>> palette(p);
  for (auto& [v, fl] : palette) {
    v = c.get<std::uint8_t>("palette");
    fl = c.get<std::uint8_t>("palette");
    const bool known = v < std::size(kRecordVerdictNames) ||
                       (v >= kVerdictLostBase && static_cast<std::uint32_t>(v - kVerdictLostBase) < stages);
    if (!known) c.fail("link verdict " + std::to_string(v) + " is not a known code");
    if (fl > 7) c.fail("link flags " + std::to_string(fl));
  }
  const int bits = bits_for(p);
  const auto packed = c.bytes((std::size_t{n} * static_cast<std::size_t>(bits) + 7) / 8, "verdicts");
  for (std::size_t i = 0; i < n; ++i) {
    std::size_t k = 0;
    if (bits > 0) {
      const std::size_t bit = i * static_cast<std::size_t>(bits);
      k = (packed[bit / 8] >> (bit % 8)) & ((1u << bits) - 1);
    }
    if (k >= p) c.fail("verdict index " + std::to_string(k) + " beyond a palette of " + std::to_string(p));
    links[i].verdict = palette[k].first;
    links[i].flags = palette[k].second;
  }
  return links;
}

}  // namespace

void FrameEncoder::tick(std::string& out, const TickFrame& f, bool compress) {
  if (compress) {
    std::string raw;
    tick(raw, f, false);
    const uLong n = static_cast<uLong>(raw.size() - 5);
    uLongf packed_len = compressBound(n);
    std::string packed(packed_len, '\0');
    if (compress2(reinterpret_cast<Bytef*>(packed.data()), &packed_len,
                  reinterpret_cast<const Bytef*>(raw.data() + 5), n, 6) != Z_OK) {
      throw std::runtime_error("recording: zlib compress2 failed");
    }
    const std::size_t at = out.size();
    put<std::uint32_t>(out, 0);
    put<std::uint8_t>(out, static_cast<std::uint8_t>(RecordFrameType::kTick) | kCompressed);
    put<std::uint32_t>(out, static_cast<std::uint32_t>(n));
    out.append(packed.data(), packed_len);
    finish_frame(out, at);
    return;
  }
  const std::size_t robots = f.robots.size();
  const std::size_t at = begin_frame(out, RecordFrameType::kTick);
  put<std::int64_t>(out, f.tick);
  put<std::uint64_t>(out, f.blocks);
  put<std::uint64_t>(out, f.inaccuracies);
  put<std::uint32_t>(out, static_cast<std::uint32_t>(f.robots.size()));
  for (const RecordedRobot& r : f.robots) {
    put(out, r.x);
    put(out, r.y);
    put(out, r.heading);
    put(out, r.state);
    put(out, r.carrying);
  }
  put<std::uint16_t>(out, static_cast<std::uint16_t>(f.block_cells.size()));
  for (std::int32_t c : f.block_cells) put(out, c);
  put<std::uint32_t>(out, static_cast<std::uint32_t>(f.broadcasts.size()));
  for (const RecordedBroadcast& b : f.broadcasts) {
    put(out, b.sender);
    put(out, b.sent_ns);
    put<std::uint8_t>(out, static_cast<std::uint8_t>(b.bytes.size()));
    out.append(reinterpret_cast<const char*>(b.bytes.data()), b.bytes.size());
    put<std::uint32_t>(out, b.travelling);
    put_links(out, b.links, robots);
  }
  finish_frame(out, at);
}

void FrameEncoder::belief(std::string& out, const BeliefFrame& f) {
  const std::size_t at = begin_frame(out, RecordFrameType::kBelief);
  put(out, f.tick);
  put(out, f.robot);
  put<std::uint8_t>(out, f.keyframe ? 1 : 0);
  put<std::uint32_t>(out, static_cast<std::uint32_t>(f.cells.size()));
  for (const BeliefCell& c : f.cells) {
    put(out, c.cell);
    put(out, c.state);
    put(out, c.block);
    put(out, c.tau);
  }
  finish_frame(out, at);
}

void FrameEncoder::sample(std::string& out, const SampleFrame& f) {
  const std::size_t at = begin_frame(out, RecordFrameType::kSample);
  put(out, f.tick);
  put<std::uint32_t>(out, static_cast<std::uint32_t>(f.values.size()));
  for (std::uint64_t v : f.values) put(out, v);
  finish_frame(out, at);
}

void FrameEncoder::nodes(std::string& out, const NodesFrame& f) {
  const std::size_t at = begin_frame(out, RecordFrameType::kNodes);
  put(out, f.tick);
  put<std::uint32_t>(out, static_cast<std::uint32_t>(f.nodes.size()));
  for (const RecordedNode& n : f.nodes) {
    put(out, n.id);
    put(out, n.x);
    put(out, n.y);
  }
  finish_frame(out, at);
}

void FrameEncoder::end(std::string& out, const EndFrame& f) {
  const std::size_t at = begin_frame(out, RecordFrameType::kEnd);
  put(out, f.blocks);
  put(out, f.inaccuracies);
  put(out, f.hash);
  put(out, f.ticks);
  finish_frame(out, at);
}

std::string FrameEncoder::file_start(std::string_view header_json) {
  std::string out(kRecordingMagic, sizeof kRecordingMagic);
  put<std::uint32_t>(out, kRecordingVersion);
  put<std::uint32_t>(out, static_cast<std::uint32_t>(header_json.size()));
  out.append(header_json);
  return out;
}

namespace {

// A check that a frame's tick is not before the last one's (and, for a
// tick frame, after it); it fails through the frame's cursor.
using TickCheck = std::function<void(std::int64_t tick, bool advance)>;

TickFrame read_tick_frame(Cursor& c, const Recording& rec, std::uint64_t cells, const TickCheck& check_tick) {
  TickFrame f;
  f.tick = c.get<std::int64_t>("tick");
  check_tick(f.tick, true);
  f.blocks = c.get<std::uint64_t>("blocks");
  f.inaccuracies = c.get<std::uint64_t>("inaccuracies");
  const auto n = c.get<std::uint32_t>("robot count");
  if (n != rec.robots) c.fail(std::to_string(n) + " robots, the header says " + std::to_string(rec.robots));
  c.need_items(n, 14, "robots");
  f.robots.resize(n);
  for (RecordedRobot& r : f.robots) {
    r.x = c.get<float>("robot");
    r.y = c.get<float>("robot");
    r.heading = c.get<float>("robot");
    r.state = c.get<std::uint8_t>("robot");
    r.carrying = c.get<std::uint8_t>("robot");
    if (r.state >= std::size(kRecordStateNames))
      c.fail("robot state " + std::to_string(r.state) + " is not a known state");
    if (r.carrying > rec.blocks)
      c.fail("a robot carries block " + std::to_string(r.carrying) + " of " + std::to_string(rec.blocks));
  }
  const auto nb = c.get<std::uint16_t>("block count");
  if (nb != rec.blocks) c.fail(std::to_string(nb) + " blocks, the header says " + std::to_string(rec.blocks));
  f.block_cells.resize(nb);
  for (std::int32_t& cell : f.block_cells) {
    cell = c.get<std::int32_t>("block cell");
    if (cell < -1 || static_cast<std::int64_t>(cell) >= static_cast<std::int64_t>(cells))
      c.fail("block cell " + std::to_string(cell) + " outside the grid");
  }
  const auto nc = c.get<std::uint32_t>("broadcast count");
  c.need_items(nc, 21, "broadcasts");
  f.broadcasts.resize(nc);
  for (RecordedBroadcast& b : f.broadcasts) {
    b.sender = c.get<std::uint32_t>("broadcast");
    if (b.sender >= rec.robots) c.fail("broadcast sender " + std::to_string(b.sender) + " is not a robot");
    b.sent_ns = c.get<std::int64_t>("broadcast");
    const auto fl = c.get<std::uint8_t>("broadcast");
    if (fl > 32) c.fail("a broadcast frame of " + std::to_string(fl) + " bytes (at most 32)");
    const auto fb = c.bytes(fl, "broadcast frame");
    b.bytes.assign(fb.begin(), fb.end());
    b.travelling = c.get<std::uint32_t>("broadcast");
    b.links = get_links(c, rec.robots, rec.stages);
  }
  return f;
}

BeliefFrame read_belief_frame(Cursor& c, const Recording& rec, std::uint64_t cells, const TickCheck& check_tick) {
  BeliefFrame f;
  f.tick = c.get<std::int64_t>("tick");
  check_tick(f.tick, false);
  f.robot = c.get<std::uint32_t>("robot");
  if (f.robot >= rec.robots) c.fail("belief of robot " + std::to_string(f.robot) + ", not a robot");
  const auto k = c.get<std::uint8_t>("keyframe");
  if (k > 1) c.fail("keyframe flag " + std::to_string(k));
  f.keyframe = k == 1;
  const auto n = c.get<std::uint32_t>("cell count");
  c.need_items(n, 10, "belief cells");
  f.cells.resize(n);
  for (BeliefCell& cell : f.cells) {
    cell.cell = c.get<std::uint32_t>("belief cell");
    cell.state = c.get<std::uint8_t>("belief cell");
    cell.block = c.get<std::uint8_t>("belief cell");
    cell.tau = c.get<float>("belief cell");
    if (cell.cell >= cells) c.fail("belief cell " + std::to_string(cell.cell) + " outside the grid");
    if (cell.state > 2) c.fail("belief state " + std::to_string(cell.state));
    if (!(cell.tau >= 0.0f && cell.tau <= 1.0f)) c.fail("belief tau outside [0, 1]");
  }
  if (!f.keyframe && std::none_of(rec.beliefs.begin(), rec.beliefs.end(),
                                  [&](const BeliefFrame& b) { return b.robot == f.robot; })) {
    c.fail("robot " + std::to_string(f.robot) + "'s first belief frame is not a keyframe");
  }
  return f;
}

}  // namespace

namespace {

// The magic, version and JSON header of a recording, into `rec`; returns
// the header's length (its frames start at byte 16 + that).
std::uint32_t read_header(std::span<const std::uint8_t> bytes, Recording& rec) {
  if (bytes.size() < 16 || std::memcmp(bytes.data(), kRecordingMagic, sizeof kRecordingMagic) != 0) {
    throw RecordingError("recording: not a waggle recording (the file does not start with \"WAGGLREC\")");
  }
  Cursor head(bytes.subspan(8, 8), 8);
  rec.version = head.get<std::uint32_t>("version");
  if (rec.version != kRecordingVersion) {
    throw RecordingError("recording: format version " + std::to_string(rec.version) + ", this waggle reads version " +
                         std::to_string(kRecordingVersion));
  }
  const auto hlen = head.get<std::uint32_t>("header length");
  if (hlen > kMaxHeaderBytes || hlen > bytes.size() - 16) {
    throw RecordingError("recording: header length " + std::to_string(hlen) +
                         " runs past the end of the file or over " + std::to_string(kMaxHeaderBytes) + " bytes");
  }
  rec.header_json.assign(reinterpret_cast<const char*>(bytes.data() + 16), hlen);
  const nlohmann::json h = nlohmann::json::parse(rec.header_json, nullptr, /*allow_exceptions=*/false);
  if (!h.is_object()) throw RecordingError("recording: the header is not a JSON object");
  if (!h.contains("format") || h["format"] != "waggle-recording") {
    throw RecordingError("recording: the header's \"format\" is not \"waggle-recording\"");
  }
  // The run's timing: a page plays ticks at tick_ms each and reads frames
  // every record_every ticks; a zero in any would divide by zero there.
  for (const char* key : {"ticks", "tick_ms", "record_every"}) {
    if (header_uint(h, nullptr, key, 4'000'000'000u) == 0) {
      throw RecordingError(std::string("recording: header ") + key + " is 0; it must be at least 1");
    }
  }
  rec.robots = header_uint(h, "robots", "count", 10'000'000);
  rec.blocks = header_uint(h, "arena", "blocks", 255);
  rec.cols = header_uint(h, "arena", "cols", 256);
  rec.rows = header_uint(h, "arena", "rows", 256);
  if (!h.contains("stages") || !h["stages"].is_array() || h["stages"].size() > 255 - kVerdictLostBase) {
    throw RecordingError("recording: header \"stages\" is missing or not a list of at most " +
                         std::to_string(255 - kVerdictLostBase) + " stage labels");
  }
  rec.stages = static_cast<std::uint32_t>(h["stages"].size());
  return hlen;
}

}  // namespace

Recording read_recording(std::span<const std::uint8_t> bytes) {
  Recording rec;
  const std::uint32_t hlen = read_header(bytes, rec);
  const std::uint64_t cells = std::uint64_t{rec.cols} * rec.rows;

  std::size_t at = 16 + hlen;
  bool ended = false;
  std::int64_t last_tick = -1;
  while (at < bytes.size()) {
    if (ended) throw RecordingError("recording: byte " + std::to_string(at) + ": a frame after the end frame");
    if (bytes.size() - at < 5)
      throw RecordingError("recording: byte " + std::to_string(at) + ": the file ends inside a frame's length");
    std::uint32_t len;
    std::memcpy(&len, bytes.data() + at, 4);
    const std::uint8_t raw_type = bytes[at + 4];
    if (len > kMaxRecordFrameBytes || len > bytes.size() - at - 5) {
      throw RecordingError("recording: byte " + std::to_string(at) + ": a frame of " + std::to_string(len) +
                           " bytes runs past the end of the file (cut short?)");
    }
    std::span<const std::uint8_t> payload = bytes.subspan(at + 5, len);
    std::vector<std::uint8_t> inflated;
    std::uint8_t type = raw_type;
    if ((raw_type & kCompressed) != 0) {
      type = raw_type & static_cast<std::uint8_t>(~kCompressed);
      if (len < 4)
        throw RecordingError("recording: byte " + std::to_string(at) + ": a compressed frame without its length");
      std::uint32_t raw_len;
      std::memcpy(&raw_len, payload.data(), 4);
      if (raw_len > kMaxRecordFrameBytes) {
        throw RecordingError("recording: byte " + std::to_string(at) + ": a compressed frame of " +
                             std::to_string(raw_len) + " bytes (at most " + std::to_string(kMaxRecordFrameBytes) + ")");
      }
      inflated.resize(raw_len);
      uLongf out_len = raw_len;
      const int z = uncompress(inflated.data(), &out_len, payload.data() + 4, static_cast<uLong>(len - 4));
      if (z != Z_OK || out_len != raw_len) {
        throw RecordingError("recording: byte " + std::to_string(at) + ": a compressed frame does not inflate to its " +
                             std::to_string(raw_len) + " bytes (zlib: " + zError(z) + ")");
      }
      payload = inflated;
    }
    Cursor c(payload, at + 5);
    const auto check_tick = [&](std::int64_t t, bool advance) {
      if (t < 0 || t < last_tick || (advance && t == last_tick && !rec.ticks.empty() && rec.ticks.back().tick == t)) {
        c.fail("tick " + std::to_string(t) + " out of order (after " + std::to_string(last_tick) + ")");
      }
      last_tick = t;
    };
    switch (static_cast<RecordFrameType>(type)) {
      case RecordFrameType::kTick:
        rec.ticks.push_back(read_tick_frame(c, rec, cells, check_tick));
        break;
      case RecordFrameType::kBelief:
        rec.beliefs.push_back(read_belief_frame(c, rec, cells, check_tick));
        break;
      case RecordFrameType::kSample: {
        SampleFrame f;
        f.tick = c.get<std::int64_t>("tick");
        check_tick(f.tick, false);
        const auto n = c.get<std::uint32_t>("value count");
        c.need_items(n, 8, "values");
        f.values.resize(n);
        for (std::uint64_t& v : f.values) v = c.get<std::uint64_t>("value");
        rec.samples.push_back(std::move(f));
        break;
      }
      case RecordFrameType::kNodes: {
        NodesFrame f;
        f.tick = c.get<std::int64_t>("tick");
        check_tick(f.tick, false);
        const auto n = c.get<std::uint32_t>("node count");
        c.need_items(n, 12, "nodes");
        f.nodes.resize(n);
        for (RecordedNode& node : f.nodes) {
          node.id = c.get<std::uint32_t>("node");
          node.x = c.get<float>("node");
          node.y = c.get<float>("node");
          if (node.id < rec.robots) c.fail("external node " + std::to_string(node.id) + " has a robot's id");
          if (!std::isfinite(node.x) || !std::isfinite(node.y)) c.fail("a node position that is not finite");
        }
        rec.nodes.push_back(std::move(f));
        break;
      }
      case RecordFrameType::kEnd:
        rec.end.blocks = c.get<std::uint64_t>("end");
        rec.end.inaccuracies = c.get<std::uint64_t>("end");
        rec.end.hash = c.get<std::uint64_t>("end");
        rec.end.ticks = c.get<std::int64_t>("end");
        ended = true;
        break;
      default:
        throw RecordingError("recording: byte " + std::to_string(at) + ": unknown frame type " + std::to_string(type));
    }
    if (c.left() != 0) c.fail(std::to_string(c.left()) + " bytes left over at the end of the frame");
    at += 5 + std::size_t{len};
  }
  if (!ended) throw RecordingError("recording: no end frame (the run was cut short or the file truncated)");
  return rec;
}

Recording read_recording_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw RecordingError("cannot open recording '" + path + "'");
  std::vector<std::uint8_t> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  try {
    return read_recording(bytes);
  } catch (const RecordingError& e) {
    throw RecordingError(path + ": " + e.what());
  }
}

}  // namespace waggle::experiment
