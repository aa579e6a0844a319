#include "net/trace.h"

#include <pcap/pcap.h>

#include <cerrno>
#include <cstring>
#include <stdexcept>

namespace waggle::net {

namespace {

std::string errno_text() { return std::strerror(errno); }

void rename_into_place(const std::string& partial, const std::string& path) {
  if (std::rename(partial.c_str(), path.c_str()) != 0) {
    const std::string why = errno_text();
    std::remove(partial.c_str());
    throw std::runtime_error("cannot write " + path + ": rename from " + partial +
                             " failed: " + why);
  }
}

}  // namespace

// ---------------------------------------------------------------------------

PcapWriter::PcapWriter(const std::string& path)
    : path_(path), partial_(path + ".partial"), held_(partial_) {
  pcap_t* p =
      pcap_open_dead_with_tstamp_precision(kPcapLinkType, 65535, PCAP_TSTAMP_PRECISION_NANO);
  if (p == nullptr)
    throw std::runtime_error("cannot open pcap file " + path + ": pcap_open_dead failed");
  pcap_dumper_t* d = pcap_dump_open(p, partial_.c_str());
  if (d == nullptr) {
    const std::string why = pcap_geterr(p);
    pcap_close(p);
    throw std::runtime_error("cannot open pcap file " + path + ": " + why);
  }
  pcap_ = p;
  dumper_ = d;
}

PcapWriter::~PcapWriter() {
  if (!committed_) {
    close_handles();
    std::remove(partial_.c_str());
  }
}

void PcapWriter::close_handles() {
  if (dumper_ != nullptr) pcap_dump_close(static_cast<pcap_dumper_t*>(dumper_));
  if (pcap_ != nullptr) pcap_close(static_cast<pcap_t*>(pcap_));
  dumper_ = nullptr;
  pcap_ = nullptr;
}

void PcapWriter::write(std::int64_t time_ns, std::uint32_t sender, std::uint32_t offered,
                       const Frame& frame) {
  std::uint8_t rec[kPcapRecordHeaderBytes + kMaxFrameBytes];
  const std::size_t n = frame.size();
  const auto put32 = [&rec](std::size_t at, std::uint32_t v) {
    for (int i = 0; i < 4; ++i) rec[at + i] = static_cast<std::uint8_t>(v >> (8 * i));
  };
  rec[0] = kPcapRecordMagic;
  rec[1] = kPcapRecordVersion;
  rec[2] = static_cast<std::uint8_t>(n);
  rec[3] = static_cast<std::uint8_t>(n >> 8);
  put32(4, sender);
  put32(8, offered);
  std::memcpy(rec + kPcapRecordHeaderBytes, frame.data(), n);
  pcap_pkthdr h{};
  h.ts.tv_sec = static_cast<decltype(h.ts.tv_sec)>(time_ns / 1'000'000'000);
  // With nanosecond precision libpcap writes tv_usec as nanoseconds.
  h.ts.tv_usec = static_cast<decltype(h.ts.tv_usec)>(time_ns % 1'000'000'000);
  h.caplen = static_cast<bpf_u_int32>(kPcapRecordHeaderBytes + n);
  h.len = h.caplen;
  pcap_dump(static_cast<unsigned char*>(dumper_), &h, rec);
  ++records_;
}

void PcapWriter::commit() {
  if (committed_) return;
  auto* d = static_cast<pcap_dumper_t*>(dumper_);
  const bool bad = pcap_dump_flush(d) != 0 || std::ferror(pcap_dump_file(d)) != 0;
  close_handles();
  if (bad) {
    std::remove(partial_.c_str());
    committed_ = true;
    throw std::runtime_error("cannot write pcap file " + path_ + ": write failed");
  }
  committed_ = true;
  rename_into_place(partial_, path_);
  held_.release();
}

// ---------------------------------------------------------------------------

TraceWriter::TraceWriter(const std::string& path)
    : path_(path), partial_(path + ".partial"), held_(partial_) {
  file_ = std::fopen(partial_.c_str(), "w");
  if (file_ == nullptr)
    throw std::runtime_error("cannot open trace file " + path + ": " + errno_text());
  std::fputs("time_ns,sender,receiver,verdict,cause,latency_ns\n", file_);
}

TraceWriter::~TraceWriter() {
  if (!committed_) {
    if (file_ != nullptr) std::fclose(file_);
    std::remove(partial_.c_str());
  }
}

void TraceWriter::row(std::int64_t time_ns, std::uint32_t sender, std::uint32_t receiver,
                      std::string_view verdict, std::string_view cause, std::int64_t latency_ns) {
  if (latency_ns >= 0) {
    std::fprintf(file_, "%lld,%u,%u,%.*s,%.*s,%lld\n", static_cast<long long>(time_ns), sender,
                 receiver, static_cast<int>(verdict.size()), verdict.data(),
                 static_cast<int>(cause.size()), cause.data(), static_cast<long long>(latency_ns));
  } else {
    std::fprintf(file_, "%lld,%u,%u,%.*s,%.*s,\n", static_cast<long long>(time_ns), sender,
                 receiver, static_cast<int>(verdict.size()), verdict.data(),
                 static_cast<int>(cause.size()), cause.data());
  }
  ++rows_;
}

void TraceWriter::commit() {
  if (committed_) return;
  const bool bad = std::fflush(file_) != 0 || std::ferror(file_) != 0;
  const bool close_bad = std::fclose(file_) != 0;
  file_ = nullptr;
  committed_ = true;
  if (bad || close_bad) {
    std::remove(partial_.c_str());
    throw std::runtime_error("cannot write trace file " + path_ + ": write failed");
  }
  rename_into_place(partial_, path_);
  held_.release();
}

}  // namespace waggle::net
