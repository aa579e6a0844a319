#include "net/trace.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <pcap/pcap.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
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

TEST_F(TraceTest, PcapRecordsEveryTransmissionWithSimulatedTime) {
  const std::string file = path("run.pcap");
  core::Simulator sim;
  {
    Medium m(sim, parse_channel("ideal"), 1, core::Time::ms(200));
    m.open_pcap(file);
    RadioPort& a = m.add_node();
    RadioPort& b = m.add_node();
    m.set_position(b.id(), 1, 0);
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
  char err[PCAP_ERRBUF_SIZE];
  pcap_t* p =
      pcap_open_offline_with_tstamp_precision(file.c_str(), PCAP_TSTAMP_PRECISION_NANO, err);
  ASSERT_NE(p, nullptr) << err;
  EXPECT_EQ(pcap_datalink(p), DLT_USER0);
  struct Rec {
    std::int64_t ns;
    std::string hex;
  };
  std::vector<Rec> recs;
  pcap_pkthdr* h = nullptr;
  const u_char* data = nullptr;
  while (pcap_next_ex(p, &h, &data) == 1) {
    ASSERT_EQ(h->caplen, 6u);
    ASSERT_EQ(h->len, 6u);
    recs.push_back(Rec{static_cast<std::int64_t>(h->ts.tv_sec) * 1'000'000'000 + h->ts.tv_usec,
                       to_hex(std::span<const std::uint8_t>(data, 6))});
  }
  pcap_close(p);
  ASSERT_EQ(recs.size(), 3u);
  EXPECT_EQ(recs[0].ns, 0);
  EXPECT_EQ(recs[0].hex, "112a03000780");
  EXPECT_EQ(recs[1].ns, 1'500'000'007);
  EXPECT_EQ(recs[1].hex, "0102020000ff");
  EXPECT_EQ(recs[2].ns, 3'000'000'000);
  EXPECT_EQ(recs[2].hex, "030401000900");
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
  char err[PCAP_ERRBUF_SIZE];
  pcap_t* p = pcap_open_offline_with_tstamp_precision(file.c_str(), PCAP_TSTAMP_PRECISION_NANO, err);
  ASSERT_NE(p, nullptr) << err;
  std::vector<std::string> hex;
  pcap_pkthdr* h = nullptr;
  const u_char* data = nullptr;
  while (pcap_next_ex(p, &h, &data) == 1) {
    ASSERT_EQ(h->caplen, h->len);
    hex.push_back(to_hex(std::span<const std::uint8_t>(data, h->caplen)));
  }
  pcap_close(p);
  EXPECT_EQ(hex, (std::vector<std::string>{"ab", "0102030405060708090a0b0c0d0e0f1011121314"}));
}

TEST_F(TraceTest, TsharkReadsThePcapIfInstalled) {
  if (std::system("command -v tshark > /dev/null 2>&1") != 0)
    GTEST_SKIP() << "tshark not installed";
  const std::string file = path("t.pcap");
  {
    PcapWriter w(file);
    w.write(200'000'000, Frame{0x11, 0x2a, 0x03, 0x00, 0x07, 0x80});
    w.commit();
  }
  const std::string out = path("t.txt");
  const std::string cmd = "tshark -r '" + file + "' -T fields -e frame.time_relative -e data > '" +
                          out + "' 2>/dev/null";
  ASSERT_EQ(std::system(cmd.c_str()), 0);
  EXPECT_THAT(slurp(out), HasSubstr("112a03000780"));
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
