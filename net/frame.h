#pragma once
// Frame: the bytes one broadcast carries, opaque to the radio.
//
// The medium, the channel stages, pcap and the trace move frames without
// reading them: what the bytes mean is the sender's and the receivers' affair
// (the paper's 6-byte belief packet is robots/message.h). A frame holds 0 to
// kMaxFrameBytes bytes and knows its length; pcap records that length, and
// the corrupt stage flips bits of whatever the frame holds.

#include <algorithm>
#include <array>
#include <cassert>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <initializer_list>
#include <span>
#include <string>
#include <string_view>

namespace waggle::net {

// The longest frame the radio carries, in bytes. The paper's packet is 6.
inline constexpr std::size_t kMaxFrameBytes = 32;

class Frame {
 public:
  Frame() = default;
  // REQUIRES: bytes.size() <= kMaxFrameBytes.
  explicit Frame(std::span<const std::uint8_t> bytes) { assign(bytes); }
  // Frame{0x11, 0x2a, ...}. REQUIRES: at most kMaxFrameBytes bytes.
  Frame(std::initializer_list<std::uint8_t> bytes)  // NOLINT(google-explicit-constructor)
      : Frame(std::span<const std::uint8_t>(bytes.begin(), bytes.size())) {}

  void assign(std::span<const std::uint8_t> bytes) {
    assert(bytes.size() <= kMaxFrameBytes);
    size_ = static_cast<std::uint8_t>(std::min(bytes.size(), kMaxFrameBytes));
    std::copy_n(bytes.begin(), size_, bytes_.begin());
    std::fill(bytes_.begin() + size_, bytes_.end(), std::uint8_t{0});
  }

  std::size_t size() const { return size_; }
  bool empty() const { return size_ == 0; }
  const std::uint8_t* data() const { return bytes_.data(); }
  std::uint8_t* data() { return bytes_.data(); }
  const std::uint8_t* begin() const { return bytes_.data(); }
  const std::uint8_t* end() const { return bytes_.data() + size_; }
  // REQUIRES: i < size().
  std::uint8_t operator[](std::size_t i) const { return bytes_[i]; }
  std::uint8_t& operator[](std::size_t i) { return bytes_[i]; }
  std::span<const std::uint8_t> bytes() const { return {bytes_.data(), size_}; }
  operator std::span<const std::uint8_t>() const { return bytes(); }  // NOLINT

  // Bytes beyond size() are always zero, so the lengths and the words up to
  // the length decide: a 6-byte frame is one 8-byte comparison, not a call
  // to memcmp over the whole array (receivers compare frames in their hot
  // loop).
  friend bool operator==(const Frame& a, const Frame& b) {
    if (a.size_ != b.size_) return false;
    for (std::size_t k = 0; k < a.size_; k += 8) {
      std::uint64_t x = 0, y = 0;
      std::memcpy(&x, a.bytes_.data() + k, 8);
      std::memcpy(&y, b.bytes_.data() + k, 8);
      if (x != y) return false;
    }
    return true;
  }

 private:
  static_assert(kMaxFrameBytes % 8 == 0, "operator== reads whole 8-byte words");
  std::array<std::uint8_t, kMaxFrameBytes> bytes_{};
  std::uint8_t size_ = 0;
};

// "112a03000780" (lower-case hex, no separators).
std::string to_hex(std::span<const std::uint8_t> bytes);
// Parses hex (separators ' ', ':' and '-' allowed); false on a bad digit or odd count.
bool from_hex(std::string_view text, std::string& bytes_out);

}  // namespace waggle::net
