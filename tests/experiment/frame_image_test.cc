#include "experiment/frame_image.h"

#include <gtest/gtest.h>
#include <zlib.h>

#include <cmath>
#include <string>

namespace waggle::experiment {
namespace {

// A 10 m x 5 m arena of 0.5 m cells: the nest at the left, a source at the
// right, one block, two robots and one integrated link between them.
Recording small_recording() {
  Recording r;
  r.header_json = R"({"arena":{"width_m":10,"height_m":5,"cell_m":0.5,"cols":20,"rows":10,
    "nest":{"x_m":1,"y_m":2.5,"width_m":2,"height_m":5},"distribution":"single_source",
    "source":{"x0_m":8,"x1_m":10,"y0_m":0,"y1_m":5}},
    "robots":{"count":2,"radius_m":0.2},"verdicts":["pending","integrated","stale"],"verdict_lost_base":16,
    "states":["explore","to_block","pickup_wait","to_nest","in_nest","drop_wait"]})";
  r.robots = 2;
  r.cols = 20;
  r.rows = 10;
  TickFrame t;
  t.tick = 10;
  t.robots.resize(2);
  t.robots[0] = {4.0f, 2.5f, 0.0f, 0, 0};  // exploring
  t.robots[1] = {6.0f, 2.5f, 3.14f, 3, 0};  // carrying (to_nest), no block drawn on it
  t.block_cells = {4 * 20 + 17};             // cell (17, 4): x 8.5..9 m, y 2..2.5 m
  RecordedBroadcast b;
  b.sender = 0;
  b.bytes = {1, 2, 3, 0, 4, 5};
  b.links = {{1, kVerdictIntegrated, 0}};
  t.broadcasts = {b};
  r.ticks = {t};
  return r;
}

std::uint32_t rgba(std::uint32_t rgb) {
  return 0xff000000u | ((rgb & 0xff) << 16) | (rgb & 0xff00) | ((rgb >> 16) & 0xff);
}

TEST(FrameImage, DrawsTheArenaBlocksRobotsAndLinksInThePagesColours) {
  const Recording r = small_recording();
  const FrameImage im = draw_frame(r, 0, 200);
  ASSERT_EQ(im.width, 200);
  ASSERT_EQ(im.height, 100);
  const auto at = [&](double x, double y) {
    const Pixel p = pixel_of(r, 200, x, y);
    return im.at(p.x, p.y);
  };
  EXPECT_EQ(at(1.0, 4.0), rgba(0xfff3c4));   // nest
  EXPECT_EQ(at(9.5, 0.5), rgba(0xeeeeee));   // source
  EXPECT_EQ(at(8.75, 2.25), rgba(0x8c564b)); // the block's cell
  EXPECT_EQ(at(5.0, 4.0), rgba(0xffffff));   // open floor
  EXPECT_EQ(at(4.0, 2.6), rgba(0x4e79a7));   // robot 0 (exploring), off its heading stroke
  EXPECT_EQ(at(6.0, 2.6), rgba(0x59a14f));   // robot 1 (carrying)
  // Midway along the link: integrated green at 0.8 over white.
  const std::uint32_t mid = at(5.0, 2.5);
  EXPECT_EQ(mid & 0xff, static_cast<std::uint32_t>(std::lround(255 * 0.2 + 0x2c * 0.8)));
  EXPECT_EQ((mid >> 8) & 0xff, static_cast<std::uint32_t>(std::lround(255 * 0.2 + 0xa0 * 0.8)));
}

TEST(FrameImage, ThePngHoldsTheImageExactly) {
  const FrameImage im = draw_frame(small_recording(), 0, 64);
  const std::string png = encode_png(im);
  ASSERT_GT(png.size(), 33u);
  EXPECT_EQ(png.substr(0, 8), std::string("\x89PNG\r\n\x1a\n", 8));
  const auto u32 = [&](std::size_t at) {
    return (std::uint32_t(std::uint8_t(png[at])) << 24) | (std::uint32_t(std::uint8_t(png[at + 1])) << 16) |
           (std::uint32_t(std::uint8_t(png[at + 2])) << 8) | std::uint32_t(std::uint8_t(png[at + 3]));
  };
  EXPECT_EQ(png.substr(12, 4), "IHDR");
  EXPECT_EQ(u32(16), 64u);
  EXPECT_EQ(u32(20), 32u);
  // The IHDR's CRC; the chunks after it: tEXt naming waggle, then IDAT.
  EXPECT_EQ(u32(29), static_cast<std::uint32_t>(crc32(0, reinterpret_cast<const Bytef*>(png.data() + 12), 17)));
  std::size_t idat = 0;
  bool named = false;
  for (std::size_t at = 33; at + 12 <= png.size() && !idat; at += 12 + u32(at)) {
    const std::string type = png.substr(at + 4, 4);
    if (type == "tEXt") named = png.substr(at + 8, u32(at)) == std::string("Software") + '\0' + kPngSoftware;
    if (type == "IDAT") idat = at;
  }
  EXPECT_TRUE(named);
  ASSERT_GT(idat, 0u);
  const std::uint32_t len = u32(idat);
  std::string raw(static_cast<std::size_t>(32) * (1 + 64 * 4), '\0');
  uLongf raw_len = static_cast<uLongf>(raw.size());
  ASSERT_EQ(uncompress(reinterpret_cast<Bytef*>(raw.data()), &raw_len,
                       reinterpret_cast<const Bytef*>(png.data() + idat + 8), len),
            Z_OK);
  ASSERT_EQ(raw_len, raw.size());
  for (int y = 0; y < 32; ++y) {
    ASSERT_EQ(raw[static_cast<std::size_t>(y) * 257], 0) << y;
    for (int x = 0; x < 64; ++x) {
      const std::size_t o = static_cast<std::size_t>(y) * 257 + 1 + 4 * x;
      const std::uint32_t p = std::uint32_t(std::uint8_t(raw[o])) | (std::uint32_t(std::uint8_t(raw[o + 1])) << 8) |
                              (std::uint32_t(std::uint8_t(raw[o + 2])) << 16) |
                              (std::uint32_t(std::uint8_t(raw[o + 3])) << 24);
      ASSERT_EQ(p, im.at(x, y)) << x << "," << y;
    }
  }
  EXPECT_EQ(png.substr(png.size() - 8, 4), "IEND");
}

TEST(FrameImage, RefusesAHeaderWithoutTheArenaAndABadWidth) {
  Recording r = small_recording();
  EXPECT_THROW((void)draw_frame(r, 0, 8), RecordingError);
  EXPECT_THROW((void)draw_frame(r, 1, 200), RecordingError);
  r.header_json = R"({"robots":{"count":2}})";
  EXPECT_THROW((void)draw_frame(r, 0, 200), RecordingError);
}

}  // namespace
}  // namespace waggle::experiment
