// The radio's opaque frame (net/frame.h) and its hex helpers.

#include "net/frame.h"

#include <gtest/gtest.h>

#include <cstdint>
#include <string>
#include <vector>

namespace waggle::net {
namespace {

TEST(Frame, HoldsItsBytesAndLength) {
  const Frame empty;
  EXPECT_EQ(empty.size(), 0u);
  EXPECT_TRUE(empty.empty());
  const Frame f = {0x11, 0x2a, 0x03};
  ASSERT_EQ(f.size(), 3u);
  EXPECT_EQ(f[1], 0x2a);
  EXPECT_EQ(std::vector<std::uint8_t>(f.begin(), f.end()), (std::vector<std::uint8_t>{0x11, 0x2a, 0x03}));
  EXPECT_EQ(f.bytes().size(), 3u);
  std::vector<std::uint8_t> longest(kMaxFrameBytes);
  for (std::size_t i = 0; i < longest.size(); ++i) longest[i] = static_cast<std::uint8_t>(i);
  const Frame full(longest);
  ASSERT_EQ(full.size(), kMaxFrameBytes);
  EXPECT_EQ(full[kMaxFrameBytes - 1], kMaxFrameBytes - 1);
}

TEST(Frame, LengthIsPartOfEquality) {
  EXPECT_EQ((Frame{1, 2, 0}), (Frame{1, 2, 0}));
  EXPECT_NE((Frame{1, 2}), (Frame{1, 2, 0}));  // same bytes shown, one longer
  EXPECT_NE((Frame{1, 2, 3}), (Frame{1, 2, 4}));
  // Reassigning a shorter frame clears what lay beyond it.
  Frame f = {9, 9, 9, 9};
  f.assign(std::vector<std::uint8_t>{1, 2});
  EXPECT_EQ(f, (Frame{1, 2}));
}

TEST(FrameHex, ToAndFrom) {
  std::string bytes;
  ASSERT_TRUE(from_hex("112a03000780", bytes));
  ASSERT_EQ(bytes.size(), 6u);
  EXPECT_EQ(static_cast<unsigned char>(bytes[1]), 0x2a);
  ASSERT_TRUE(from_hex("11:2A-03 00 07 80", bytes));
  EXPECT_EQ(to_hex(std::span(reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size())),
            "112a03000780");
  EXPECT_FALSE(from_hex("112a0", bytes));  // odd count
  EXPECT_FALSE(from_hex("11zz", bytes));   // bad digit
  ASSERT_TRUE(from_hex("", bytes));
  EXPECT_TRUE(bytes.empty());
  const Frame all = {0x00, 0x0f, 0xf0, 0xff, 0x5a, 0xa5};
  EXPECT_EQ(to_hex(all), "000ff0ff5aa5");
}

}  // namespace
}  // namespace waggle::net
