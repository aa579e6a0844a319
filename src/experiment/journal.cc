#include "experiment/journal.h"

#include <array>
#include <charconv>
#include <cstdint>
#include <sstream>
#include <system_error>
#include <vector>

#include "experiment/output.h"

namespace waggle::experiment {
namespace {

namespace fs = std::filesystem;

// 2: a "trips" line (robots::TripCounters) after "comm".
constexpr std::string_view kMagic = "waggle-run 2";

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

 private:
  std::string_view rest_;
  std::string_view cur_;
  bool ok_ = true;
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
  os << "end\n";
  return os.str();
}

std::optional<RunResult> decode_run(std::string_view text, std::string_view fingerprint) {
  Reader in(text);
  RunResult r;
  if (!in.line(kMagic)) return std::nullopt;
  in.end_of_line();
  if (!in.line("fingerprint") || in.token() != fingerprint) return std::nullopt;
  in.end_of_line();
  if (!in.line("result")) return std::nullopt;
  r.blocks = in.integer<std::uint64_t>();
  r.inaccuracies = in.integer<std::uint64_t>();
  r.performance = in.real();
  r.events_executed = in.integer<std::uint64_t>();
  r.robot_ticks = in.integer<std::uint64_t>();
  r.wall_seconds = in.real();
  r.hash = in.integer<std::uint64_t>(16);
  in.end_of_line();
  if (!in.line("comm")) return std::nullopt;
  for (const auto& f : robots::kCommCounterFields) f.of(r.comm) = in.integer<std::uint64_t>();
  in.end_of_line();
  if (!in.line("trips")) return std::nullopt;
  for (const auto& f : robots::kTripCounterFields) f.of(r.trips) = in.integer<std::uint64_t>();
  in.end_of_line();
  if (!in.line("medium")) return std::nullopt;
  for (const auto& f : net::kMediumCounterFields) f.of(r.medium) = in.integer<std::uint64_t>();
  const auto stages = in.integer<std::uint32_t>();
  in.end_of_line();
  if (!in.ok() || stages > 256) return std::nullopt;
  for (std::uint32_t k = 0; k < stages; ++k) {
    if (!in.line("stage")) return std::nullopt;
    const std::string_view label = in.token();
    const auto lost = in.integer<std::uint64_t>();
    in.end_of_line();
    if (!in.ok() || !plain_label(label)) return std::nullopt;
    r.medium.lost_by_stage.emplace_back(std::string(label), lost);
  }
  if (!in.line("series")) return std::nullopt;
  const auto rows = in.integer<std::uint64_t>();
  in.end_of_line();
  if (!in.ok() || rows > text.size()) return std::nullopt;  // a row takes more than one byte
  r.series.resize(static_cast<std::size_t>(rows));
  for (IntervalRow& row : r.series) {
    if (!in.line("row")) return std::nullopt;
    row.tick = in.integer<std::int64_t>();
    for (const auto& f : kIntervalRowFields) f.of(row) = in.integer<std::uint64_t>();
    in.end_of_line();
    if (!in.ok()) return std::nullopt;
  }
  if (!in.line("end")) return std::nullopt;
  in.end_of_line();
  if (!in.ok() || !in.at_end()) return std::nullopt;
  return r;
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
  const std::optional<std::string> text = read_file(file(condition, index));
  if (!text) return std::nullopt;
  return decode_run(*text, fingerprint);
}

}  // namespace waggle::experiment
