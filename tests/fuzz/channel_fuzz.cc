// Fuzz target: the channel spec parser (net::parse_channel, net/channel.h).
//
// The input is a spec string. parse_channel must either build a channel or
// throw ChannelSpecError (std::invalid_argument) pointing inside the spec;
// nothing else may escape. A built channel's describe() is its canonical spec:
// it must parse back to a channel with the same description and properties.
// A few links are then evaluated: latency is never negative, and a
// deterministic channel delivers unchanged after its constant latency.

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <string>
#include <string_view>

#include "net/channel.h"

namespace {

// What a failure prints besides its message: the input and its canonical form.
std::string_view g_spec;
std::string g_canon;

[[noreturn]] void fail(const char* what, const std::string& detail = "") {
  std::fprintf(stderr, "channel invariant violated: %s\n  spec: %.*s\n  canonical: %s\n  %s\n", what,
               static_cast<int>(g_spec.size()), g_spec.data(), g_canon.c_str(), detail.c_str());
  std::abort();
}

void check(bool ok, const char* what) {
  if (!ok) fail(what);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace waggle;
  const std::string spec(reinterpret_cast<const char*>(data), size);
  g_spec = spec;
  g_canon.clear();

  std::unique_ptr<net::Channel> c;
  try {
    c = net::parse_channel(spec);
  } catch (const net::ChannelSpecError& e) {
    check(e.column() >= 1 && e.length() >= 1, "error column and length are >= 1");
    if (e.column() + e.length() - 1 > spec.size() + 1) fail("error caret lies within the spec", e.what());
    check(std::string_view(e.what()).rfind("bad channel spec: ", 0) == 0, "error message prefix");
    return 0;
  }
  check(c != nullptr, "parse_channel returns a channel");
  check(c->stage_count() >= 1 && c->stage_count() <= 255, "1 to 255 stages");
  const std::string canon = c->describe();
  g_canon = canon;
  for (std::size_t i = 0; i < c->stage_count(); ++i) {
    const net::Stage& s = c->stage(i);
    check(!s.name().empty(), "stage has a name");
    check(s.describe().rfind(std::string(s.name()), 0) == 0, "stage description starts with its name");
  }

  // describe() parses back to the same channel.
  std::unique_ptr<net::Channel> again;
  try {
    again = net::parse_channel(canon);
  } catch (const std::invalid_argument& e) {
    fail("describe() parses back", e.what());
  }
  check(again->describe() == canon, "describe() is canonical");
  check(again->stage_count() == c->stage_count(), "same stage count after round trip");
  check(again->reach_m() == c->reach_m() || (std::isnan(again->reach_m()) && std::isnan(c->reach_m())),
        "same reach after round trip");
  check(again->deterministic() == c->deterministic(), "same determinism after round trip");
  check(again->constant_latency() == c->constant_latency(), "same constant latency after round trip");
  check(again->collide_airtime() == c->collide_airtime(), "same airtime after round trip");
  check(c->reach_m() > 0, "reach is positive");

  // A few links, inside and at the edge of the reach.
  const net::Frame sent = {0x11, 0x2a, 0x03, 0x00, 0x07, 0x80};
  const double r = std::isfinite(c->reach_m()) ? c->reach_m() : 2.0;
  const double distances[] = {0.0, 0.5 * r, r};
  c->reset(20240611);
  for (net::NodeId s = 0; s < 3; ++s) {
    for (net::NodeId t = 0; t < 3; ++t) {
      if (s == t) continue;
      for (double d : distances) {
        net::Verdict v;
        v.bytes = sent;
        c->evaluate(net::LinkInput{s, t, d * d, core::Time::ms(200 * (s + t))}, v);
        if (v.latency < core::Time{}) fail("latency is never negative", v.latency.to_string());
        check(!v.duplicated || v.duplicate_extra >= core::Time{}, "duplicate delay is never negative");
        check(v.airtime == c->collide_airtime(), "airtime is the collide stage's");
        check(v.delivered || v.cause < c->stage_count(), "a drop names a stage");
        if (c->deterministic() && d * d < c->reach_m() * c->reach_m()) {
          check(v.delivered && v.bytes == sent && v.latency == c->constant_latency(),
                "a deterministic channel delivers unchanged after its constant latency");
        }
      }
    }
  }
  check(c->link_count() <= 6, "at most one state per directed link");
  return 0;
}
