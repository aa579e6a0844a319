#pragma once
// A recorded tick frame drawn as a PNG (`waggle view REC --frame T --png
// FILE`): what the browser viewer draws with its default layers, without a
// browser. The arena fills `width` pixels (height to scale, y up): the
// source and the nest, blocks as cells, the tick's links as one-pixel lines
// coloured by verdict (lost ones faint), robots as discs coloured by state
// with a heading stroke, a carried block as a square on its robot, and the
// beliefs of `belief_robot` (>= 0, when the recording holds them) as the
// page shades them. Colours are the page's (src/view/page/viewer.js).

#include <cstdint>
#include <string>

#include "experiment/recording.h"

namespace waggle::experiment {

struct FrameImage {
  int width = 0, height = 0;
  std::vector<std::uint32_t> rgba;  // row-major from the top, 0xAABBGGRR
  std::uint32_t at(int x, int y) const { return rgba[static_cast<std::size_t>(y) * width + x]; }
};

// The frame at rec.ticks[frame_index] drawn `width` pixels wide (16..8192).
// Throws RecordingError for a header without the arena's geometry.
FrameImage draw_frame(const Recording& rec, std::size_t frame_index, int width, int belief_robot = -1);

// `image` encoded as a PNG file (8-bit RGBA, zlib-compressed rows), with a
// tEXt chunk "Software" = kPngSoftware (how waggle knows a picture it drew).
inline constexpr const char* kPngSoftware = "waggle view --png";
std::string encode_png(const FrameImage& image);

// The pixel of world point (x_m, y_m) in an image of rec drawn `width` wide.
struct Pixel {
  int x = 0, y = 0;
};
Pixel pixel_of(const Recording& rec, int width, double x_m, double y_m);

}  // namespace waggle::experiment
