#include "robots/message.h"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace waggle::robots {
namespace {

using net::Frame;
using net::to_hex;

Packet example() {
  Packet p;
  p.x = 17;
  p.y = 42;
  p.state = CellState::kHasBlock;
  p.entity = 7;
  p.pheromone = Packet::quantize_tau(0.5);
  return p;
}

TEST(PacketEncode, ExampleFromTheModelByteByByte) {
  const Frame f = encode(example());
  EXPECT_EQ(f[0], 0x11);
  EXPECT_EQ(f[1], 0x2a);
  EXPECT_EQ(f[2], 0x03);
  EXPECT_EQ(f[3], 0x00);
  EXPECT_EQ(f[4], 0x07);
  EXPECT_EQ(f[5], 0x80);
  EXPECT_EQ(to_hex(f), "112a03000780");
}

// Each field lands in its own byte and touches no other.
TEST(PacketEncode, EveryFieldOwnsExactlyItsByte) {
  const Frame base = encode(example());
  struct Case {
    std::size_t offset;
    void (*edit)(Packet&);
    std::uint8_t expect;
  };
  const Case cases[] = {
      {kOffsetX, [](Packet& p) { p.x = 0xfe; }, 0xfe},
      {kOffsetY, [](Packet& p) { p.y = 0x01; }, 0x01},
      {kOffsetState, [](Packet& p) { p.state = CellState::kEmpty; }, 0x02},
      {kOffsetEntity, [](Packet& p) { p.entity = 0xff; }, 0xff},
      {kOffsetPheromone, [](Packet& p) { p.pheromone = 0x00; }, 0x00},
  };
  for (const Case& c : cases) {
    Packet p = example();
    c.edit(p);
    const Frame f = encode(p);
    for (std::size_t i = 0; i < kPacketSize; ++i) {
      if (i == c.offset) {
        EXPECT_EQ(f[i], c.expect) << "byte " << i;
      } else {
        EXPECT_EQ(f[i], base[i]) << "byte " << i << " changed when editing byte " << c.offset;
      }
    }
  }
}

TEST(PacketEncode, StateBytesAndReservedAlwaysZero) {
  Packet p = example();
  p.state = CellState::kUnknown;
  EXPECT_EQ(encode(p)[kOffsetState], 1);
  p.state = CellState::kEmpty;
  EXPECT_EQ(encode(p)[kOffsetState], 2);
  p.state = CellState::kHasBlock;
  EXPECT_EQ(encode(p)[kOffsetState], 3);
  EXPECT_EQ(encode(p)[kOffsetReserved], 0);
}

TEST(PacketTau, QuantizeRoundsAndClamps) {
  EXPECT_EQ(Packet::quantize_tau(0.0), 0);
  EXPECT_EQ(Packet::quantize_tau(1.0), 255);
  EXPECT_EQ(Packet::quantize_tau(0.5), 128);  // round(127.5) = 128
  EXPECT_EQ(Packet::quantize_tau(1.0 / 255.0), 1);
  EXPECT_EQ(Packet::quantize_tau(0.4 / 255.0), 0);
  EXPECT_EQ(Packet::quantize_tau(0.6 / 255.0), 1);
  EXPECT_EQ(Packet::quantize_tau(-0.3), 0);
  EXPECT_EQ(Packet::quantize_tau(7.0), 255);
  EXPECT_EQ(Packet::quantize_tau(std::nan("")), 0);
  Packet p;
  p.pheromone = 51;
  EXPECT_DOUBLE_EQ(p.tau(), 0.2);
}

TEST(PacketDecode, RoundTripOverAllStatesAndEdgeValues) {
  const std::uint8_t edges[] = {0, 1, 2, 127, 128, 254, 255};
  const CellState states[] = {CellState::kUnknown, CellState::kEmpty, CellState::kHasBlock};
  int n = 0;
  for (CellState s : states) {
    for (std::uint8_t x : edges) {
      for (std::uint8_t y : edges) {
        for (std::uint8_t e : edges) {
          for (std::uint8_t ph : edges) {
            Packet p;
            p.x = x;
            p.y = y;
            p.state = s;
            p.entity = e;
            p.pheromone = ph;
            const Frame f = encode(p);
            const DecodeResult r = decode(f);
            ASSERT_TRUE(r.ok());
            ASSERT_EQ(r.packet(), p);
            ++n;
          }
        }
      }
    }
  }
  EXPECT_EQ(n, 3 * 7 * 7 * 7 * 7);
}

TEST(PacketDecode, WrongSizes) {
  const std::vector<std::uint8_t> big(64, 1);
  for (std::size_t n : {0u, 1u, 5u, 7u, 12u, 64u}) {
    std::vector<std::uint8_t> b(big.begin(), big.begin() + static_cast<long>(n));
    if (n > kOffsetState) b[kOffsetState] = 3;
    if (n > kOffsetReserved) b[kOffsetReserved] = 0;
    const DecodeResult r = decode(b);
    ASSERT_FALSE(r.ok()) << n;
    EXPECT_EQ(r.error(), DecodeError::kWrongSize) << n;
  }
}

TEST(PacketDecode, EveryInvalidStateByte) {
  Frame f = encode(example());
  for (int s = 0; s < 256; ++s) {
    f[kOffsetState] = static_cast<std::uint8_t>(s);
    const DecodeResult r = decode(f);
    if (s >= 1 && s <= 3) {
      EXPECT_TRUE(r.ok()) << s;
    } else {
      ASSERT_FALSE(r.ok()) << s;
      EXPECT_EQ(r.error(), DecodeError::kInvalidState) << s;
    }
  }
}

TEST(PacketDecode, EveryNonZeroReservedByte) {
  Frame f = encode(example());
  for (int v = 1; v < 256; ++v) {
    f[kOffsetReserved] = static_cast<std::uint8_t>(v);
    const DecodeResult r = decode(f);
    ASSERT_FALSE(r.ok()) << v;
    EXPECT_EQ(r.error(), DecodeError::kReservedNonZero) << v;
  }
}

TEST(PacketEncode, TheFrameIsExactlySixBytes) {
  EXPECT_EQ(encode(example()).size(), kPacketSize);
  EXPECT_EQ(encode(example()).bytes().size(), 6u);
}

TEST(PacketDecode, FirstFaultWinsSizeThenStateThenReserved) {
  Frame f = encode(example());
  f[kOffsetState] = 0;
  f[kOffsetReserved] = 9;
  EXPECT_EQ(decode(f).error(), DecodeError::kInvalidState);
  const std::vector<std::uint8_t> short_bad = {1, 2, 0, 9, 0};
  EXPECT_EQ(decode(short_bad).error(), DecodeError::kWrongSize);
}

TEST(PacketDecode, ErrorsHaveNames) {
  EXPECT_NE(to_string(DecodeError::kWrongSize).find("6 bytes"), std::string_view::npos);
  EXPECT_NE(to_string(DecodeError::kInvalidState).find("state"), std::string_view::npos);
  EXPECT_NE(to_string(DecodeError::kReservedNonZero).find("reserved"), std::string_view::npos);
}

TEST(PacketState, NamesParseBack) {
  for (CellState s : {CellState::kUnknown, CellState::kEmpty, CellState::kHasBlock}) {
    CellState out{};
    ASSERT_TRUE(parse_cell_state(to_string(s), out));
    EXPECT_EQ(out, s);
  }
  CellState out{};
  EXPECT_TRUE(parse_cell_state("3", out));
  EXPECT_EQ(out, CellState::kHasBlock);
  EXPECT_FALSE(parse_cell_state("hasblock", out));
  EXPECT_FALSE(parse_cell_state("0", out));
}

// The codec contract shared with the Python client (tests/net/bridge/codec_test.py):
// every vector's fields encode to its bytes, and its bytes decode to its fields.
TEST(PacketVectors, EncodeAndDecodeEveryVector) {
  std::ifstream in(std::string(WAGGLE_SOURCE_DIR) + "/tests/robots/packet_vectors.csv");
  ASSERT_TRUE(in) << "tests/robots/packet_vectors.csv";
  std::string line;
  int vectors = 0;
  bool header = true;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    if (header) {
      EXPECT_EQ(line, "x,y,state,entity,tau,bytes");
      header = false;
      continue;
    }
    std::stringstream row(line);
    std::string x, y, state, entity, tau, hex;
    ASSERT_TRUE(std::getline(row, x, ',') && std::getline(row, y, ',') && std::getline(row, state, ',') &&
                std::getline(row, entity, ',') && std::getline(row, tau, ',') && std::getline(row, hex))
        << line;
    Packet p;
    p.x = static_cast<std::uint8_t>(std::stoi(x));
    p.y = static_cast<std::uint8_t>(std::stoi(y));
    p.state = static_cast<CellState>(std::stoi(state));
    p.entity = static_cast<std::uint8_t>(std::stoi(entity));
    p.pheromone = Packet::quantize_tau(std::stod(tau));
    EXPECT_EQ(to_hex(encode(p)), hex) << line;
    const DecodeResult d = decode(encode(p));
    ASSERT_TRUE(d.ok()) << line;
    EXPECT_EQ(d.packet().x, p.x);
    EXPECT_EQ(d.packet().y, p.y);
    EXPECT_EQ(d.packet().state, p.state);
    EXPECT_EQ(d.packet().entity, p.entity);
    EXPECT_EQ(d.packet().pheromone, p.pheromone);
    ++vectors;
  }
  EXPECT_GE(vectors, 10);
}

}  // namespace
}  // namespace waggle::robots
