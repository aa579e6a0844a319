#include "net/trace.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <pcap/pcap.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include "net/medium.h"

namespace waggle::net {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

class TraceTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ =
        fs::temp_directory_path() /
        ("waggle_net_trace_" + std::to_string(::testing::UnitTest::GetInstance()->random_seed()) +
         "_" + ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string path(const std::string& name) const { return (dir_ / name).string(); }
  fs::path dir_;
};

std::string slurp(const std::string& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// One pcap record, its header (net/trace.h) read back field by field.
struct Record {
  std::int64_t ns = 0;
  std::uint32_t caplen = 0;
  std::uint8_t magic = 0;
  std::uint8_t version = 0;
  std::uint16_t length = 0;
  std::uint32_t sender = 0;
  std::uint32_t offered = 0;
  std::string frame_hex;   // the bytes after the header
  std::string record_hex;  // the whole record
};

std::uint32_t le32(const u_char* p) {
  return static_cast<std::uint32_t>(p[0]) | static_cast<std::uint32_t>(p[1]) << 8 |
         static_cast<std::uint32_t>(p[2]) << 16 | static_cast<std::uint32_t>(p[3]) << 24;
}

// The records of `file`; fails the test (and returns what it read) on a
// record shorter than the header or whose captured and wire lengths differ.
std::vector<Record> read_pcap(const std::string& file) {
  std::vector<Record> out;
  char err[PCAP_ERRBUF_SIZE];
  pcap_t* p = pcap_open_offline_with_tstamp_precision(file.c_str(), PCAP_TSTAMP_PRECISION_NANO, err);
  if (p == nullptr) {
    ADD_FAILURE() << "cannot read " << file << ": " << err;
    return out;
  }
  EXPECT_EQ(pcap_datalink(p), DLT_USER0);
  pcap_pkthdr* h = nullptr;
  const u_char* data = nullptr;
  while (pcap_next_ex(p, &h, &data) == 1) {
    EXPECT_EQ(h->caplen, h->len);
    if (h->caplen < kPcapRecordHeaderBytes) {
      ADD_FAILURE() << "record " << out.size() << " of " << h->caplen << " bytes is shorter than the header";
      break;
    }
    Record r;
    r.ns = static_cast<std::int64_t>(h->ts.tv_sec) * 1'000'000'000 + h->ts.tv_usec;
    r.caplen = h->caplen;
    r.magic = data[0];
    r.version = data[1];
    r.length = static_cast<std::uint16_t>(data[2] | data[3] << 8);
    r.sender = le32(data + 4);
    r.offered = le32(data + 8);
    r.frame_hex = to_hex(std::span<const std::uint8_t>(data + kPcapRecordHeaderBytes,
                                                       h->caplen - kPcapRecordHeaderBytes));
    r.record_hex = to_hex(std::span<const std::uint8_t>(data, h->caplen));
    out.push_back(r);
  }
  pcap_close(p);
  return out;
}

TEST_F(TraceTest, PcapRecordsEveryTransmissionWithSimulatedTime) {
  const std::string file = path("run.pcap");
  core::Simulator sim;
  {
    Medium m(sim, parse_channel("ideal"), 1, core::Time::ms(200));
    m.open_pcap(file);
    RadioPort& a = m.add_node();
    RadioPort& b = m.add_node();
    m.set_position(b.id(), 0.5, 0);
    m.set_position(m.add_node().id(), 5, 0);  // out of range of both
    RadioPort* ap = &a;
    RadioPort* bp = &b;
    a.send(Frame{0x11, 0x2a, 0x03, 0x00, 0x07, 0x80});
    sim.schedule_at(core::Time::ms(1500) + core::Time::ns(7), core::EventClass::kTick, [bp] {
      bp->send(Frame{1, 2, 2, 0, 0, 255});
    });
    sim.schedule_at(core::Time::s(3), core::EventClass::kTick, [ap] {
      ap->send(Frame{3, 4, 1, 0, 9, 0});
      ap->send(Frame{3, 4, 1, 0, 9, 1});  // refused: not transmitted, not recorded
    });
    sim.run();
    EXPECT_FALSE(fs::exists(file));  // only the partial file until committed
    EXPECT_TRUE(fs::exists(file + ".partial"));
    m.close_traces();
    EXPECT_TRUE(fs::exists(file));
    EXPECT_FALSE(fs::exists(file + ".partial"));
  }
  const std::vector<Record> recs = read_pcap(file);
  ASSERT_EQ(recs.size(), 3u);
  for (const Record& r : recs) {
    EXPECT_EQ(r.caplen, kPcapRecordHeaderBytes + 6);
    EXPECT_EQ(r.magic, 0x57);
    EXPECT_EQ(r.version, 1);
    EXPECT_EQ(r.length, 6);
    EXPECT_EQ(r.offered, 1u);  // each hears the other; the third is out of range
  }
  EXPECT_EQ(recs[0].ns, 0);
  EXPECT_EQ(recs[0].sender, 0u);
  EXPECT_EQ(recs[0].frame_hex, "112a03000780");
  EXPECT_EQ(recs[1].ns, 1'500'000'007);
  EXPECT_EQ(recs[1].sender, 1u);
  EXPECT_EQ(recs[1].frame_hex, "0102020000ff");
  EXPECT_EQ(recs[2].ns, 3'000'000'000);
  EXPECT_EQ(recs[2].sender, 0u);
  EXPECT_EQ(recs[2].frame_hex, "030401000900");
}

// pcap records each frame's real length: the radio carries any length.
TEST_F(TraceTest, PcapRecordsEachFramesLength) {
  const std::string file = path("lengths.pcap");
  core::Simulator sim;
  {
    Medium m(sim, parse_channel("ideal"), 1, core::Time::ms(200));
    m.open_pcap(file);
    RadioPort& a = m.add_node();
    RadioPort* ap = &a;
    a.send(Frame{0xab});
    sim.schedule_at(core::Time::ms(200), core::EventClass::kTick, [ap] {
      ap->send(Frame{1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16, 17, 18, 19, 20});
    });
    sim.run();
    m.close_traces();
  }
  std::vector<std::string> hex;
  std::vector<std::uint32_t> lengths, caplens;
  for (const Record& r : read_pcap(file)) {
    hex.push_back(r.frame_hex);
    lengths.push_back(r.length);
    caplens.push_back(r.caplen);
  }
  EXPECT_EQ(hex, (std::vector<std::string>{"ab", "0102030405060708090a0b0c0d0e0f1011121314"}));
  EXPECT_EQ(lengths, (std::vector<std::uint32_t>{1, 20}));
  EXPECT_EQ(caplens, (std::vector<std::uint32_t>{13, 32}));
}

// The header byte by byte: magic, version, u16 length, u32 sender, u32
// offered, all little-endian, then the frame.
TEST_F(TraceTest, PcapRecordHeaderIsLittleEndianAndFixedSize) {
  const std::string file = path("h.pcap");
  {
    PcapWriter w(file);
    w.write(5, 0x01020304, 0x0a0b0c0d, Frame{0x11, 0x2a, 0x03, 0x00, 0x07, 0x80});
    w.write(6, 0, 0, Frame{});
    w.commit();
  }
  const std::vector<Record> recs = read_pcap(file);
  ASSERT_EQ(recs.size(), 2u);
  EXPECT_EQ(recs[0].record_hex, "57010600" "04030201" "0d0c0b0a" "112a03000780");
  EXPECT_EQ(recs[0].sender, 0x01020304u);
  EXPECT_EQ(recs[1].record_hex, "57010000" "00000000" "00000000");
}

// Read back, each record names the node that sent it and how many nodes were
// within reach, as the medium decided them (the CSV trace's links agree),
// under a channel decided once per broadcast and one drawn link by link.
TEST_F(TraceTest, PcapRecordsNameTheSenderAndTheNodesInReach) {
  for (const std::string spec : {"range(2)", "range(2) | delay(uniform, 1ms, 5ms)"}) {
    SCOPED_TRACE(spec);
    const std::string file = path("senders.pcap");
    const std::string csv = path("senders.csv");
    core::Simulator sim;
    {
      Medium m(sim, parse_channel(spec), 2, core::Time::ms(200));
      m.open_pcap(file);
      m.open_trace(csv);
      for (int i = 0; i < 5; ++i) m.add_node();
      // 0 1 2 on a line 1.5 m apart, 3 one metre beside 2, 4 far away.
      m.set_position(0, 0, 0);
      m.set_position(1, 1.5, 0);
      m.set_position(2, 3, 0);
      m.set_position(3, 3, 1);
      m.set_position(4, 50, 0);
      m.port(2).send(Frame{2, 2, 2, 0, 0, 0});
      m.port(4).send(Frame{4, 4, 1, 0, 0, 0});
      sim.schedule_at(core::Time::ms(400), core::EventClass::kTick, [&m] {
        m.port(0).send(Frame{0, 0, 3, 0, 9, 200});
        m.port(3).send(Frame{3, 3, 2, 0, 0, 1});
      });
      sim.run();
      m.close_traces();
    }
    const std::vector<Record> recs = read_pcap(file);
    ASSERT_EQ(recs.size(), 4u);
    const std::vector<std::uint32_t> sent_by{2, 4, 0, 3};
    const std::vector<std::uint32_t> in_reach{2, 0, 1, 2};  // 2: 1, 3; 4: none; 0: 1; 3: 1, 2
    const std::vector<std::string> frames{"020202000000", "040401000000", "0000030009c8", "030302000001"};
    for (std::size_t i = 0; i < recs.size(); ++i) {
      EXPECT_EQ(recs[i].sender, sent_by[i]) << "record " << i;
      EXPECT_EQ(recs[i].offered, in_reach[i]) << "record " << i;
      EXPECT_EQ(recs[i].frame_hex, frames[i]) << "record " << i;
    }
    // Every link in the trace has a record with its send time and sender,
    // and as many links as the record says were offered.
    std::istringstream rows(slurp(csv));
    std::string line;
    std::getline(rows, line);  // header
    std::map<std::pair<std::int64_t, std::uint32_t>, std::uint32_t> links;
    while (std::getline(rows, line)) {
      std::istringstream cells(line);
      std::string t, sender;
      std::getline(cells, t, ',');
      std::getline(cells, sender, ',');
      ++links[{std::stoll(t), static_cast<std::uint32_t>(std::stoul(sender))}];
    }
    EXPECT_EQ(links.size(), 3u);
    std::map<std::pair<std::int64_t, std::uint32_t>, std::uint32_t> offered;
    for (const Record& r : recs)
      if (r.offered > 0) offered[{r.ns, r.sender}] = r.offered;
    EXPECT_EQ(links, offered);
  }
}

TEST_F(TraceTest, TsharkReadsThePcapIfInstalled) {
  if (std::system("command -v tshark > /dev/null 2>&1") != 0)
    GTEST_SKIP() << "tshark not installed";
  const std::string file = path("t.pcap");
  {
    PcapWriter w(file);
    w.write(200'000'000, 3, 1, Frame{0x11, 0x2a, 0x03, 0x00, 0x07, 0x80});
    w.commit();
  }
  const std::string out = path("t.txt");
  const std::string cmd = "tshark -r '" + file + "' -T fields -e frame.time_relative -e data > '" +
                          out + "' 2>/dev/null";
  ASSERT_EQ(std::system(cmd.c_str()), 0);
  EXPECT_THAT(slurp(out), HasSubstr("570106000300000001000000112a03000780"));
}

TEST_F(TraceTest, UncommittedFilesAreDeleted) {
  const std::string pcap = path("failed.pcap");
  const std::string csv = path("failed.csv");
  {
    core::Simulator sim;
    Medium m(sim, parse_channel("ideal"), 1, core::Time::ms(200));
    m.open_pcap(pcap);
    m.open_trace(csv);
    m.add_node();
    m.add_node();
    m.port(0).send(Frame{1, 1, 1, 0, 0, 0});
    sim.run();
    EXPECT_TRUE(fs::exists(pcap + ".partial"));
    EXPECT_TRUE(fs::exists(csv + ".partial"));
  }  // destroyed without close_traces(): a failed run
  EXPECT_FALSE(fs::exists(pcap));
  EXPECT_FALSE(fs::exists(csv));
  EXPECT_FALSE(fs::exists(pcap + ".partial"));
  EXPECT_FALSE(fs::exists(csv + ".partial"));
}

TEST_F(TraceTest, OpenFailureNamesThePath) {
  core::Simulator sim;
  Medium m(sim, parse_channel("ideal"), 1, core::Time::ms(200));
  const std::string bad = path("no/such/dir/x.pcap");
  try {
    m.open_pcap(bad);
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_THAT(e.what(), HasSubstr(bad));
  }
  const std::string bad_csv = path("no/such/dir/x.csv");
  try {
    m.open_trace(bad_csv);
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_THAT(e.what(), HasSubstr(bad_csv));
  }
}

TEST_F(TraceTest, CsvRowPerLinkVerdict) {
  const std::string file = path("verdicts.csv");
  core::Simulator sim;
  Medium m(sim, parse_channel("range(2) | bernoulli(1) | delay(const, 0)"), 1, core::Time::ms(200));
  Medium m2(sim, parse_channel("corrupt(1) | duplicate(1, 5ms) | delay(const, 10ms)"), 1,
            core::Time::ms(200));
  m.open_trace(file);
  m2.open_trace(path("v2.csv"));
  for (Medium* x : {&m, &m2}) {
    x->add_node();
    x->add_node();
    x->add_node();
    x->set_position(1, 1, 0);
    x->set_position(2, 5, 0);  // out of range: no row
  }
  m.port(0).send(Frame{1, 1, 1, 0, 0, 0});
  m2.port(0).send(Frame{1, 1, 1, 0, 0, 0});
  sim.run();
  m.close_traces();
  m2.close_traces();
  EXPECT_EQ(slurp(file),
            "time_ns,sender,receiver,verdict,cause,latency_ns\n"
            "0,0,1,lost,bernoulli,\n");
  EXPECT_EQ(slurp(path("v2.csv")),
            "time_ns,sender,receiver,verdict,cause,latency_ns\n"
            "0,0,1,delivered,corrupt,10000000\n"
            "0,0,1,delivered,corrupt+duplicate,15000000\n");
}

TEST_F(TraceTest, CollisionsAreTraced) {
  // 0 and 1 send at once; 2 hears both (collided), 0 and 1 hear each other.
  const std::string file = path("c.csv");
  core::Simulator sim;
  Medium m(sim, parse_channel("collide(1ms)"), 1, core::Time::ms(200));
  m.open_trace(file);
  for (int i = 0; i < 3; ++i) m.add_node();
  m.set_position(1, 1, 0);
  m.set_position(2, 0.5, 0.5);
  m.port(0).send(Frame{1, 1, 1, 0, 0, 0});
  m.port(1).send(Frame{1, 1, 1, 0, 0, 0});
  sim.run();
  m.close_traces();
  const std::string csv = slurp(file);
  EXPECT_THAT(csv, HasSubstr("\n0,0,2,collided,collide,200000000\n"));
  EXPECT_THAT(csv, HasSubstr("\n0,1,2,collided,collide,200000000\n"));
  EXPECT_THAT(csv, HasSubstr("\n0,0,1,delivered,,200000000\n"));
  EXPECT_THAT(csv, HasSubstr("\n0,1,0,delivered,,200000000\n"));
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 5);
}

}  // namespace
}  // namespace waggle::net
