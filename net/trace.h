#pragma once
// Trace files of the medium: a pcap of transmissions and a CSV of link
// verdicts. Both write to "<path>.partial" and only commit() renames it to
// `path`; destroying an uncommitted writer deletes the partial file, so a run
// that fails never leaves a half-written file that looks whole.
//
// Errors are exceptions (this is an I/O boundary): std::runtime_error naming
// the path.

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <string>
#include <string_view>

#include "core/partial_files.h"
#include "net/frame.h"

namespace waggle::net {

// pcap link type of the records: DLT_USER0 (147), "user-defined". No
// registered link type describes a radio frame with its sender, and the
// user link types are the ones libpcap reserves for a private layout; tshark
// and Wireshark show the bytes as data, or decode them with the dissector in
// tools/wireshark/waggle.lua.
inline constexpr int kPcapLinkType = 147;

// Each pcap record is a fixed 12-byte header followed by the frame's bytes
// (0 to kMaxFrameBytes; the paper's packet is 6, robots/message.h). The
// record's pcap timestamp is the simulated send time, to the nanosecond.
// Multi-byte fields are little-endian.
//
//   offset | size | field
//   -------+------+--------------------------------------------------------
//      0   |  1   | magic 0x57 ('W')
//      1   |  1   | version, 1 (kPcapRecordVersion)
//      2   |  2   | frame length in bytes, u16 (what follows the header)
//      4   |  4   | sender's node id, u32
//      8   |  4   | offered, u32: nodes within the channel's reach the frame
//          |      |   was offered to (links given to the channel; before
//          |      |   loss, collisions and duplicates, which the CSV trace
//          |      |   gives link by link)
//     12   |  n   | the frame
//
// A record's length is 12 + n. A reader checks the magic and the version; a
// layout that changes gets a new version.
inline constexpr std::uint8_t kPcapRecordMagic = 0x57;
inline constexpr std::uint8_t kPcapRecordVersion = 1;
inline constexpr std::size_t kPcapRecordHeaderBytes = 12;

class PcapWriter {
 public:
  // Opens "<path>.partial" through libpcap (pcap_open_dead + pcap_dump_open,
  // DLT_USER0, snaplen 65535, nanosecond timestamps: pcap magic 0xa1b23c4d).
  explicit PcapWriter(const std::string& path);
  ~PcapWriter();
  PcapWriter(const PcapWriter&) = delete;
  PcapWriter& operator=(const PcapWriter&) = delete;

  // One record: the header and `frame`, sent by node `sender` at simulated
  // time `time_ns` (>= 0, exact to the nanosecond) and offered to `offered`
  // nodes.
  void write(std::int64_t time_ns, std::uint32_t sender, std::uint32_t offered, const Frame& frame);
  // Flushes, closes and renames into place. Idempotent.
  void commit();
  const std::string& path() const { return path_; }
  std::uint64_t records() const { return records_; }

 private:
  void close_handles();
  std::string path_;
  std::string partial_;
  core::PartialFile held_;  // removed by a second Ctrl-C too
  void* pcap_ = nullptr;    // pcap_t*
  void* dumper_ = nullptr;  // pcap_dumper_t*
  std::uint64_t records_ = 0;
  bool committed_ = false;
};

class TraceWriter {
 public:
  // Opens "<path>.partial" and writes the header line.
  explicit TraceWriter(const std::string& path);
  ~TraceWriter();
  TraceWriter(const TraceWriter&) = delete;
  TraceWriter& operator=(const TraceWriter&) = delete;

  // time_ns,sender,receiver,verdict,cause,latency_ns; a negative latency
  // leaves that field empty (a lost frame has none).
  void row(std::int64_t time_ns, std::uint32_t sender, std::uint32_t receiver,
           std::string_view verdict, std::string_view cause, std::int64_t latency_ns);
  void commit();
  const std::string& path() const { return path_; }
  std::uint64_t rows() const { return rows_; }

 private:
  std::string path_;
  std::string partial_;
  core::PartialFile held_;  // removed by a second Ctrl-C too
  std::FILE* file_ = nullptr;
  std::uint64_t rows_ = 0;
  bool committed_ = false;
};

}  // namespace waggle::net
