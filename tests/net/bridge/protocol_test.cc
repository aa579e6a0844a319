// The bridge's datagrams: round trips, and every malformed shape refused with
// its code (net/bridge/protocol.h).
#include "net/bridge/protocol.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

namespace waggle::net::bridge {
namespace {

TEST(BridgeProtocol, ClientDatagramsRoundTrip) {
  Decoded d = decode_request(encode_hello(kAnyNode, 1.5, -2.25));
  ASSERT_TRUE(d.request);
  EXPECT_EQ(d.request->type, Type::kHello);
  EXPECT_EQ(d.request->node, kAnyNode);
  EXPECT_EQ(d.request->x_m, 1.5);
  EXPECT_EQ(d.request->y_m, -2.25);

  d = decode_request(encode_move(130, 3.0, 4.0));
  ASSERT_TRUE(d.request);
  EXPECT_EQ(d.request->type, Type::kMove);
  EXPECT_EQ(d.request->node, 130u);

  const std::vector<std::uint8_t> packet{0x11, 0x2a, 0x03, 0x00, 0x07, 0x80};
  d = decode_request(encode_send(131, packet));
  ASSERT_TRUE(d.request);
  EXPECT_EQ(d.request->type, Type::kSend);
  EXPECT_EQ(std::vector<std::uint8_t>(d.request->frame.begin(), d.request->frame.end()), packet);
  d = decode_request(encode_send(131, {}));
  ASSERT_TRUE(d.request);
  EXPECT_TRUE(d.request->frame.empty());

  d = decode_request(encode_bye(7));
  ASSERT_TRUE(d.request);
  EXPECT_EQ(d.request->type, Type::kBye);
}

TEST(BridgeProtocol, TheHeaderIsLittleEndianWithMagicAndVersion) {
  const auto b = encode_frame(0x01020304, 0x1122334455667788, 9, true, std::vector<std::uint8_t>{0xaa});
  ASSERT_EQ(b.size(), 8u + 8 + 4 + 1 + 1);
  EXPECT_EQ(b[0], 'W');
  EXPECT_EQ(b[1], 'G');
  EXPECT_EQ(b[2], kVersion);
  EXPECT_EQ(b[3], static_cast<std::uint8_t>(Type::kFrame));
  EXPECT_EQ(b[4], 0x04);
  EXPECT_EQ(b[7], 0x01);
  EXPECT_EQ(b[8], 0x88);
  EXPECT_EQ(b[15], 0x11);
  EXPECT_EQ(b[16], 9);
  EXPECT_EQ(b[20], 1);
  EXPECT_EQ(b[21], 0xaa);
  EXPECT_LE(encode_error(1, ErrorCode::kShort, std::string(500, 'x')).size(), kMaxReplyBytes);
}

ErrorCode refused(const std::vector<std::uint8_t>& d) {
  const Decoded r = decode_request(d);
  EXPECT_FALSE(r.request);
  EXPECT_FALSE(r.why.empty());
  return r.error;
}

TEST(BridgeProtocol, MalformedDatagramsAreRefusedWithTheirCode) {
  EXPECT_EQ(refused({}), ErrorCode::kBadMagic);
  EXPECT_EQ(refused({'X', 'G', 1, 1, 0, 0, 0, 0}), ErrorCode::kBadMagic);
  EXPECT_EQ(refused({'W', 'G', 1}), ErrorCode::kShort);
  auto v = encode_bye(3);
  v[2] = 2;
  EXPECT_EQ(refused(v), ErrorCode::kBadVersion);
  v = encode_hello(kAnyNode, 1, 1);
  v.pop_back();
  EXPECT_EQ(refused(v), ErrorCode::kShort);
  v = encode_move(5, 1, 1);
  v.push_back(0);
  EXPECT_EQ(refused(v), ErrorCode::kLong);
  EXPECT_EQ(refused(encode_send(5, std::vector<std::uint8_t>(kMaxFrameBytes + 1, 1))), ErrorCode::kLong);
  v = encode_bye(3);
  v.push_back(0);
  EXPECT_EQ(refused(v), ErrorCode::kLong);
  v = encode_bye(3);
  v[3] = static_cast<std::uint8_t>(Type::kFrame);  // an emulator's type, from a client
  EXPECT_EQ(refused(v), ErrorCode::kUnknownType);
  v[3] = 77;
  EXPECT_EQ(refused(v), ErrorCode::kUnknownType);
  EXPECT_EQ(refused(encode_hello(1, std::nan(""), 0)), ErrorCode::kBadPosition);
  EXPECT_EQ(refused(encode_move(1, 0, std::numeric_limits<double>::infinity())), ErrorCode::kBadPosition);
  EXPECT_EQ(refused(encode_move(1, 2e6, 0)), ErrorCode::kBadPosition);
  EXPECT_EQ(decode_request(encode_move(42, 0, 0)).node, 42u);
  const Decoded bad = decode_request(v);
  EXPECT_EQ(bad.node, 3u) << "a refusal names the node its header gave";
}

// Every prefix and every one-byte change of valid datagrams decodes to a
// request or a refusal, never anything else.
TEST(BridgeProtocol, EveryPrefixAndByteFlipIsHandled) {
  const std::vector<std::vector<std::uint8_t>> valid = {
      encode_hello(kAnyNode, 1, 2), encode_move(9, 3, 4), encode_send(9, std::vector<std::uint8_t>{1, 2, 3, 0, 5, 6}),
      encode_bye(9)};
  for (const auto& d : valid) {
    for (std::size_t n = 0; n <= d.size(); ++n) {
      const Decoded r = decode_request({d.data(), n});
      EXPECT_TRUE(r.request.has_value() != !r.why.empty());
    }
    for (std::size_t i = 0; i < d.size(); ++i) {
      for (int bit = 0; bit < 8; ++bit) {
        auto c = d;
        c[i] ^= static_cast<std::uint8_t>(1 << bit);
        const Decoded r = decode_request(c);
        EXPECT_TRUE(r.request.has_value() != !r.why.empty());
      }
    }
  }
}

}  // namespace
}  // namespace waggle::net::bridge
