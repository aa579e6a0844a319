#include "experiment/frame_image.h"

#include <zlib.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <nlohmann/json.hpp>
#include <string_view>

namespace waggle::experiment {
namespace {

struct Rgb {
  std::uint8_t r, g, b;
};
constexpr Rgb hex(std::uint32_t v) { return {std::uint8_t(v >> 16), std::uint8_t(v >> 8), std::uint8_t(v)}; }

// The page's colours.
constexpr Rgb kSource = hex(0xeeeeee), kNest = hex(0xfff3c4), kBlock = hex(0x8c564b);
constexpr Rgb kExplore = hex(0x4e79a7), kToBlock = hex(0xf28e2b), kWaiting = hex(0xb07aa1), kCarrying = hex(0x59a14f);
constexpr Rgb kIntegrated = hex(0x2ca02c), kStale = hex(0xb8b8b8), kRejected = hex(0x9467bd), kLost = hex(0xd62728);
constexpr Rgb kCollided = hex(0xff7f0e), kPending = hex(0x1f77b4), kInk = hex(0x222222), kGhost = hex(0xe4007c);
constexpr Rgb kBeliefEmpty = hex(0x1f77b4);

struct Geometry {
  double width_m = 0, height_m = 0, cell_m = 0, scale = 0;
  int cols = 0, width = 0, height = 0;
  double px(double x) const { return x * scale; }
  double py(double y) const { return height - y * scale; }
};

Geometry geometry_of(const nlohmann::json& a, int width) {
  Geometry g;
  g.width_m = a.at("width_m").get<double>();
  g.height_m = a.at("height_m").get<double>();
  g.cell_m = a.at("cell_m").get<double>();
  g.cols = a.at("cols").get<int>();
  if (!(g.width_m > 0) || !(g.height_m > 0) || !(g.cell_m > 0) || g.cols <= 0) {
    throw RecordingError("recording: the header's arena has no size");
  }
  g.width = width;
  g.scale = width / g.width_m;
  g.height = std::max(1, static_cast<int>(std::lround(g.height_m * g.scale)));
  return g;
}

class Canvas {
 public:
  explicit Canvas(FrameImage& im) : im_(im) {}
  // Blends colour c at opacity alpha over pixel (x, y); outside: nothing.
  void blend(int x, int y, Rgb c, double alpha) {
    if (x < 0 || y < 0 || x >= im_.width || y >= im_.height) return;
    std::uint32_t& p = im_.rgba[static_cast<std::size_t>(y) * im_.width + x];
    const auto mix = [alpha](std::uint32_t old, std::uint8_t v) {
      return static_cast<std::uint32_t>(std::lround(old * (1.0 - alpha) + v * alpha));
    };
    const std::uint32_t r = mix(p & 0xff, c.r), g = mix((p >> 8) & 0xff, c.g), b = mix((p >> 16) & 0xff, c.b);
    p = 0xff000000u | (b << 16) | (g << 8) | r;
  }
  void rect(double x0, double y0, double x1, double y1, Rgb c, double alpha = 1.0) {
    const int ix0 = static_cast<int>(std::floor(std::min(x0, x1))), ix1 = static_cast<int>(std::ceil(std::max(x0, x1)));
    const int iy0 = static_cast<int>(std::floor(std::min(y0, y1))), iy1 = static_cast<int>(std::ceil(std::max(y0, y1)));
    for (int y = std::max(0, iy0); y < std::min(im_.height, iy1); ++y) {
      for (int x = std::max(0, ix0); x < std::min(im_.width, ix1); ++x) blend(x, y, c, alpha);
    }
  }
  void disc(double cx, double cy, double r, Rgb c) {
    for (int y = static_cast<int>(std::floor(cy - r)); y <= static_cast<int>(std::ceil(cy + r)); ++y) {
      for (int x = static_cast<int>(std::floor(cx - r)); x <= static_cast<int>(std::ceil(cx + r)); ++x) {
        const double dx = x + 0.5 - cx, dy = y + 0.5 - cy;
        if (dx * dx + dy * dy <= r * r) blend(x, y, c, 1.0);
      }
    }
  }
  // A one-pixel line (DDA), each pixel blended once.
  void line(double x0, double y0, double x1, double y1, Rgb c, double alpha) {
    const double dx = x1 - x0, dy = y1 - y0;
    const int n = static_cast<int>(std::ceil(std::max(std::fabs(dx), std::fabs(dy))));
    int lx = -1, ly = -1;
    for (int i = 0; i <= n; ++i) {
      const double t = n > 0 ? static_cast<double>(i) / n : 0.0;
      const int x = static_cast<int>(std::floor(x0 + t * dx)), y = static_cast<int>(std::floor(y0 + t * dy));
      if (x == lx && y == ly) continue;
      lx = x, ly = y;
      blend(x, y, c, alpha);
    }
  }

 private:
  FrameImage& im_;
};

Rgb state_colour(const std::string& name) {
  if (name == "explore") return kExplore;
  if (name == "to_block") return kToBlock;
  if (name == "pickup_wait" || name == "drop_wait") return kWaiting;
  return kCarrying;
}

}  // namespace

Pixel pixel_of(const Recording& rec, int width, double x_m, double y_m) {
  const auto h = nlohmann::json::parse(rec.header_json);
  const Geometry g = geometry_of(h.at("arena"), width);
  return {static_cast<int>(std::floor(g.px(x_m))), static_cast<int>(std::floor(g.py(y_m)))};
}

FrameImage draw_frame(const Recording& rec, std::size_t frame_index, int width, int belief_robot) {
  if (width < 16 || width > 8192) throw RecordingError("recording: an image " + std::to_string(width) + " pixels wide (16..8192)");
  if (frame_index >= rec.ticks.size()) throw RecordingError("recording: no such frame");
  nlohmann::json h;
  try {
    h = nlohmann::json::parse(rec.header_json);
    const Geometry g = geometry_of(h.at("arena"), width);
    const TickFrame& f = rec.ticks[frame_index];
    FrameImage im;
    im.width = g.width;
    im.height = g.height;
    im.rgba.assign(static_cast<std::size_t>(im.width) * im.height, 0xff000000u | 0xffffffu);
    Canvas c(im);
    const auto& a = h.at("arena");
    const std::string distribution = a.value("distribution", "");
    if (distribution == "single_source" || distribution == "two_sources") {
      const auto& s = a.at("source");
      c.rect(g.px(s.at("x0_m").get<double>()), g.py(s.at("y1_m").get<double>()), g.px(s.at("x1_m").get<double>()),
             g.py(s.at("y0_m").get<double>()), kSource);
    }
    const auto& n = a.at("nest");
    const double nx = n.at("x_m").get<double>(), ny = n.at("y_m").get<double>();
    const double nw = n.at("width_m").get<double>(), nh = n.at("height_m").get<double>();
    c.rect(g.px(nx - nw / 2), g.py(ny + nh / 2), g.px(nx + nw / 2), g.py(ny - nh / 2), kNest);
    const double cell = g.cell_m * g.scale;
    const auto cell_box = [&](std::int64_t i, Rgb col, double alpha, double inset) {
      const double x = g.px(static_cast<double>(i % g.cols) * g.cell_m);
      const double y = g.py(static_cast<double>(i / g.cols + 1) * g.cell_m);
      c.rect(x + inset, y + inset, x + cell - inset, y + cell - inset, col, alpha);
    };
    std::map<std::int64_t, bool> truth;
    for (std::int32_t cellix : f.block_cells) {
      if (cellix < 0) continue;
      truth[cellix] = true;
      cell_box(cellix, kBlock, 1.0, 0.5);
    }
    // Beliefs rebuilt from the robot's last keyframe, as the page does.
    if (belief_robot >= 0) {
      std::map<std::uint32_t, BeliefCell> cells;
      for (const BeliefFrame& b : rec.beliefs) {
        if (b.tick > f.tick) break;
        if (b.robot != static_cast<std::uint32_t>(belief_robot)) continue;
        if (b.keyframe) cells.clear();
        for (const BeliefCell& bc : b.cells) {
          if (bc.state == 0) cells.erase(bc.cell);
          else cells[bc.cell] = bc;
        }
      }
      for (const auto& [i, bc] : cells) {
        if (bc.state == 2) {
          cell_box(i, kGhost, 0.15 + 0.5 * bc.tau, 0);
          if (!truth.count(i)) cell_box(i, kGhost, 0.9, 1);
        } else {
          cell_box(i, kBeliefEmpty, 0.08 + 0.3 * bc.tau, 0);
        }
      }
    }
    // Links, by verdict.
    const auto& verdicts = h.at("verdicts");
    const int lost_base = h.at("verdict_lost_base").get<int>();
    const auto colour_of = [&](std::uint8_t v, double& alpha) {
      alpha = 0.8;
      if (v >= lost_base) { alpha = 0.35; return kLost; }
      const std::string name = v < verdicts.size() ? verdicts[v].get<std::string>() : "";
      if (name == "integrated") return kIntegrated;
      if (name == "stale") { alpha = 0.25; return kStale; }
      if (name == "collided") return kCollided;
      if (name == "pending") return kPending;
      return kRejected;
    };
    for (const RecordedBroadcast& bc : f.broadcasts) {
      if (bc.sender >= f.robots.size()) continue;
      const RecordedRobot& s = f.robots[bc.sender];
      for (const RecordedLink& l : bc.links) {
        if (l.receiver >= f.robots.size()) continue;
        const RecordedRobot& r = f.robots[l.receiver];
        double alpha = 1.0;
        const Rgb col = colour_of(l.verdict, alpha);
        c.line(g.px(s.x), g.py(s.y), g.px(r.x), g.py(r.y), col, alpha);
      }
    }
    // Robots.
    const auto& states = h.at("states");
    const double rad = std::max(2.0, h.at("robots").at("radius_m").get<double>() * g.scale);
    for (const RecordedRobot& r : f.robots) {
      const std::string state = r.state < states.size() ? states[r.state].get<std::string>() : "";
      const double x = g.px(r.x), y = g.py(r.y);
      c.disc(x, y, rad, state_colour(state));
      c.line(x, y, x + rad * std::cos(r.heading), y - rad * std::sin(r.heading), kInk, 1.0);
      if (r.carrying) c.rect(x - rad / 2, y - rad / 2, x + rad / 2, y + rad / 2, kBlock);
    }
    return im;
  } catch (const nlohmann::json::exception& e) {
    throw RecordingError(std::string("recording: the header lacks what a picture needs (") + e.what() + ")");
  }
}

namespace {

void put_u32(std::string& out, std::uint32_t v) {
  for (int s = 24; s >= 0; s -= 8) out.push_back(static_cast<char>((v >> s) & 0xff));
}

void chunk(std::string& out, std::string_view type, const std::string& data) {
  put_u32(out, static_cast<std::uint32_t>(data.size()));
  std::string body(type);
  body += data;
  out += body;
  put_u32(out, static_cast<std::uint32_t>(
                   crc32(0, reinterpret_cast<const Bytef*>(body.data()), static_cast<uInt>(body.size()))));
}

}  // namespace

std::string encode_png(const FrameImage& im) {
  std::string raw;
  raw.reserve(static_cast<std::size_t>(im.height) * (1 + 4 * im.width));
  for (int y = 0; y < im.height; ++y) {
    raw.push_back(0);  // filter: none
    for (int x = 0; x < im.width; ++x) {
      const std::uint32_t p = im.at(x, y);
      raw.push_back(static_cast<char>(p & 0xff));
      raw.push_back(static_cast<char>((p >> 8) & 0xff));
      raw.push_back(static_cast<char>((p >> 16) & 0xff));
      raw.push_back(static_cast<char>((p >> 24) & 0xff));
    }
  }
  uLongf size = compressBound(static_cast<uLong>(raw.size()));
  std::string z(size, '\0');
  if (compress2(reinterpret_cast<Bytef*>(z.data()), &size, reinterpret_cast<const Bytef*>(raw.data()),
                static_cast<uLong>(raw.size()), 6) != Z_OK) {
    throw RecordingError("png: compression failed");
  }
  z.resize(size);
  std::string out("\x89PNG\r\n\x1a\n", 8);
  std::string ihdr;
  put_u32(ihdr, static_cast<std::uint32_t>(im.width));
  put_u32(ihdr, static_cast<std::uint32_t>(im.height));
  ihdr += std::string("\x08\x06\x00\x00\x00", 5);  // 8-bit RGBA, deflate, no filter method, no interlace
  chunk(out, "IHDR", ihdr);
  chunk(out, "tEXt", std::string("Software") + '\0' + kPngSoftware);
  chunk(out, "IDAT", z);
  chunk(out, "IEND", "");
  return out;
}

}  // namespace waggle::experiment
