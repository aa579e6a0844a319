#include "experiment/journal.h"

#include <algorithm>
#include <array>
#include <charconv>
#include <cstdint>
#include <optional>
#include <sstream>
#include <string>
#include <system_error>
#include <utility>
#include <vector>

#include "experiment/output.h"

namespace waggle::experiment {
namespace {

namespace fs = std::filesystem;

// 2: a "trips" line (robots::TripCounters) after "comm".
// 3: a "check" line before "end": FNV-1a 64 of every byte before it.
constexpr std::string_view kMagicTag = "waggle-run";
constexpr std::string_view kMagic = "waggle-run 3";

std::uint64_t fnv1a(std::string_view bytes) {
  std::uint64_t h = 0xcbf29ce484222325ull;
  for (const char c : bytes) {
    h ^= static_cast<unsigned char>(c);
    h *= 0x100000001b3ull;
  }
  return h;
}

std::string number(double v) {
  char buf[64];
  const auto [end, ec] = std::to_chars(buf, buf + sizeof buf, v);
  return ec == std::errc() ? std::string(buf, end) : std::string("nan");
}

std::string hex(std::uint64_t v) {
  char buf[32];
  const auto [end, ec] = std::to_chars(buf, buf + sizeof buf, v, 16);
  return std::string(buf, end);
}

// Every counter of a struct, in its table's order (core/fields.h).
template <class S, std::size_t N>
void put(std::ostringstream& os, const core::U64Field<S> (&fields)[N], const S& c) {
  for (const auto& f : fields) os << ' ' << f.of(c);
}

// Reads whitespace-separated tokens of one line at a time; any failure marks
// the record bad.
class Reader {
 public:
  explicit Reader(std::string_view text) : rest_(text) {}
  bool ok() const { return ok_; }
  // The next line, which must start with `tag` followed by a space or its end.
  bool line(std::string_view tag) {
    if (!ok_) return false;
    const auto nl = rest_.find('\n');
    if (nl == std::string_view::npos) return ok_ = false;  // every line ends with '\n'
    cur_ = rest_.substr(0, nl);
    rest_.remove_prefix(nl + 1);
    ++line_;
    if (cur_.substr(0, tag.size()) != tag) return ok_ = false;
    cur_.remove_prefix(tag.size());
    return true;
  }
  std::string_view token() {
    if (!ok_ || cur_.empty() || cur_.front() != ' ') {
      ok_ = false;
      return {};
    }
    cur_.remove_prefix(1);
    const auto sp = cur_.find(' ');
    const std::string_view t = cur_.substr(0, sp);
    cur_.remove_prefix(t.size());
    if (t.empty()) ok_ = false;
    return t;
  }
  template <class T>
  T integer(int base = 10) {
    const std::string_view t = token();
    T v{};
    const auto [p, ec] = std::from_chars(t.data(), t.data() + t.size(), v, base);
    if (ec != std::errc() || p != t.data() + t.size()) ok_ = false;
    return v;
  }
  double real() {
    const std::string_view t = token();
    double v = 0.0;
    const auto [p, ec] = std::from_chars(t.data(), t.data() + t.size(), v);
    if (ec != std::errc() || p != t.data() + t.size()) ok_ = false;
    return v;
  }
  // The line has no more tokens.
  void end_of_line() {
    if (!cur_.empty()) ok_ = false;
  }
  bool at_end() const { return rest_.empty(); }
  // The line read last (1-based), where a failure was found.
  int line_number() const { return line_; }

 private:
  std::string_view rest_;
  std::string_view cur_;
  bool ok_ = true;
  int line_ = 0;
};

bool plain_label(std::string_view s) {
  if (s.empty()) return false;
  for (const char c : s) {
    if (c == ' ' || c == '\n' || c == '\r' || c == '\t') return false;
  }
  return true;
}

}  // namespace

std::string encode_run(const RunResult& r, std::string_view fingerprint) {
  std::ostringstream os;
  os << kMagic << '\n';
  os << "fingerprint " << fingerprint << '\n';
  os << "result " << r.blocks << ' ' << r.inaccuracies << ' ' << number(r.performance) << ' ' << r.events_executed
     << ' ' << r.robot_ticks << ' ' << number(r.wall_seconds) << ' ' << hex(r.hash) << '\n';
  os << "comm";
  put(os, robots::kCommCounterFields, r.comm);
  os << "\ntrips";
  put(os, robots::kTripCounterFields, r.trips);
  os << "\nmedium";
  put(os, net::kMediumCounterFields, r.medium);
  os << ' ' << r.medium.lost_by_stage.size() << '\n';
  for (const auto& [label, lost] : r.medium.lost_by_stage) os << "stage " << label << ' ' << lost << '\n';
  os << "series " << r.series.size() << '\n';
  for (const IntervalRow& row : r.series) {
    os << "row " << row.tick;
    put(os, kIntervalRowFields, row);
    os << '\n';
  }
  std::string text = os.str();
  text += "check " + hex(fnv1a(text)) + "\nend\n";
  return text;
}

namespace {

// An entry's format line and checksum, checked before its fields: the
// offset of its "check" line, or the damage (line, why), so an edited,
// truncated or appended-to entry is told apart from a malformed one.
struct Envelope {
  std::size_t check = 0;
  std::optional<std::pair<int, std::string>> damage;
};

Envelope check_envelope(std::string_view text) {
  Envelope env;
  const auto fail = [&env](int line, std::string why) {
    env.damage.emplace(line, std::move(why));
    return env;
  };
  const std::string_view first = text.substr(0, text.find('\n'));
  if (first != kMagic) {
    if (first.substr(0, kMagicTag.size() + 1) == std::string(kMagicTag) + " ") {
      return fail(1, "written in format '" + std::string(first.substr(kMagicTag.size() + 1, 20)) +
                         "' by another waggle; this one reads '" + std::string(kMagic) + "'");
    }
    return fail(1, "not a waggle run record (no '" + std::string(kMagic) + "' line)");
  }
  const auto check = text.rfind("\ncheck ");
  if (check == std::string_view::npos) return fail(0, "no checksum line: the record is cut short");
  const int check_line =
      2 + static_cast<int>(std::count(text.begin(), text.begin() + static_cast<std::ptrdiff_t>(check), '\n'));
  {
    const std::string_view tail = text.substr(check + 1);  // "check <hex>\nend\n"
    const std::string expect = "check " + hex(fnv1a(text.substr(0, check + 1))) + "\nend\n";
    if (tail != expect) {
      if (tail.substr(0, tail.find('\n') + 1) == expect.substr(0, expect.find('\n') + 1)) {
        return fail(check_line + 1, "the record does not end with its 'end' line");
      }
      return fail(check_line, "checksum mismatch: the record was changed or cut after it was written");
    }
  }
  env.check = check;
  return env;
}

}  // namespace

JournalEntry inspect_run(std::string_view text, std::string_view fingerprint) {
  JournalEntry out;
  auto damaged = [&](int line, std::string why) {
    out.kind = JournalEntry::Kind::kDamaged;
    out.line = line;
    out.why = std::move(why);
    return out;
  };
  const Envelope env = check_envelope(text);
  if (env.damage) return damaged(env.damage->first, env.damage->second);
  const std::size_t check = env.check;
  Reader in(text.substr(0, check + 1));
  RunResult r;
  in.line(kMagic);
  in.end_of_line();
  if (!in.line("fingerprint")) return damaged(in.line_number(), "expected the 'fingerprint' line");
  const std::string_view fp = in.token();
  in.end_of_line();
  if (!in.ok()) return damaged(in.line_number(), "malformed 'fingerprint' line");
  auto fields = [&](const char* tag, auto&& read) -> bool {
    if (!in.line(tag)) return false;
    read();
    in.end_of_line();
    return in.ok();
  };
  const auto bad = [&](const char* what) {
    return damaged(in.line_number(), std::string("malformed '") + what + "' line");
  };
  if (!fields("result", [&] {
        r.blocks = in.integer<std::uint64_t>();
        r.inaccuracies = in.integer<std::uint64_t>();
        r.performance = in.real();
        r.events_executed = in.integer<std::uint64_t>();
        r.robot_ticks = in.integer<std::uint64_t>();
        r.wall_seconds = in.real();
        r.hash = in.integer<std::uint64_t>(16);
      }))
    return bad("result");
  if (!fields("comm", [&] {
        for (const auto& f : robots::kCommCounterFields) f.of(r.comm) = in.integer<std::uint64_t>();
      }))
    return bad("comm");
  if (!fields("trips", [&] {
        for (const auto& f : robots::kTripCounterFields) f.of(r.trips) = in.integer<std::uint64_t>();
      }))
    return bad("trips");
  std::uint32_t stages = 0;
  if (!fields("medium", [&] {
        for (const auto& f : net::kMediumCounterFields) f.of(r.medium) = in.integer<std::uint64_t>();
        stages = in.integer<std::uint32_t>();
      }) ||
      stages > 256)
    return bad("medium");
  for (std::uint32_t k = 0; k < stages; ++k) {
    std::string_view label;
    std::uint64_t lost = 0;
    if (!fields("stage", [&] {
          label = in.token();
          lost = in.integer<std::uint64_t>();
        }) ||
        !plain_label(label))
      return bad("stage");
    r.medium.lost_by_stage.emplace_back(std::string(label), lost);
  }
  std::uint64_t rows = 0;
  if (!fields("series", [&] { rows = in.integer<std::uint64_t>(); }) || rows > text.size()) return bad("series");
  r.series.resize(static_cast<std::size_t>(rows));  // a row takes more than one byte
  for (IntervalRow& row : r.series) {
    if (!fields("row", [&] {
          row.tick = in.integer<std::int64_t>();
          for (const auto& f : kIntervalRowFields) f.of(row) = in.integer<std::uint64_t>();
        }))
      return bad("row");
  }
  if (!in.at_end()) return damaged(in.line_number() + 1, "lines after the series that the format does not have");
  if (fp != fingerprint) {
    out.kind = JournalEntry::Kind::kOtherRun;
    return out;
  }
  out.kind = JournalEntry::Kind::kUsable;
  out.run = std::move(r);
  return out;
}

std::optional<RunResult> decode_run(std::string_view text, std::string_view fingerprint) {
  JournalEntry e = inspect_run(text, fingerprint);
  return e.kind == JournalEntry::Kind::kUsable ? std::move(e.run) : std::nullopt;
}

RunJournal::RunJournal(fs::path dir) : dir_(std::move(dir)) {
  std::error_code ec;
  fs::create_directories(dir_, ec);
  if (ec) throw OutputError("cannot create '" + dir_.string() + "': " + ec.message());
}

fs::path RunJournal::file(const std::string& condition, int index) const {
  return dir_ / (condition + ".r" + std::to_string(index) + ".run");
}

void RunJournal::save(const std::string& condition, int index, std::string_view fingerprint,
                      const RunResult& r) const {
  write_file_atomic(file(condition, index), encode_run(r, fingerprint));
}

std::optional<RunResult> RunJournal::load(const std::string& condition, int index,
                                          std::string_view fingerprint) const {
  const fs::path path = file(condition, index);
  const std::optional<std::string> text = read_file(path);
  if (!text) return std::nullopt;
  JournalEntry e = inspect_run(*text, fingerprint);
  if (e.kind == JournalEntry::Kind::kDamaged) {
    throw JournalDamage(path.string() + (e.line > 0 ? ":" + std::to_string(e.line) : std::string()) + ": " + e.why +
                        "; delete it to run that run again, or start over with --force");
  }
  return e.kind == JournalEntry::Kind::kUsable ? std::move(e.run) : std::nullopt;
}

}  // namespace waggle::experiment
