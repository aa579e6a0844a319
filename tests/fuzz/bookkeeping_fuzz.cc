// Fuzz target: the readers of waggle's own bookkeeping, what a resumed
// `waggle paper`, `claims`, `paper --report-only` and `collate` trust: a
// journal entry (experiment/journal.h), a runs table (check_runs_table) and a
// sweep's points.csv and manifest.csv (check_points_and_manifest).
//
// The first byte chooses the reader; the rest is the file (for a sweep, its
// points table, a NUL byte, then its manifest). Each must return or throw its
// error (OutputError, CollateInputError), never crash, and what it accepts
// must hold up: a journal entry re-encodes to the same bytes, an accepted runs
// table has whole B and I >= 0 on every row.

#include <charconv>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>
#include <string_view>
#include <vector>

#include "analysis/collate.h"
#include "analysis/report.h"
#include "experiment/journal.h"
#include "experiment/output.h"

namespace {

void check(bool ok, const char* what) {
  if (!ok) {
    __builtin_printf("bookkeeping invariant violated: %s\n", what);
    std::abort();
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace waggle::experiment;
  using namespace waggle::scenario;
  using namespace waggle::analysis;
  if (size == 0) return 0;
  const std::string_view text(reinterpret_cast<const char*>(data) + 1, size - 1);
  switch (data[0] % 3) {
    case 0: {
      const JournalEntry e = inspect_run(text, "fp");
      if (e.kind == JournalEntry::Kind::kUsable) {
        check(e.run.has_value(), "a usable entry holds its run");
        check(encode_run(*e.run, "fp") == text, "an accepted entry re-encodes to its own bytes");
      } else {
        check(!e.run.has_value(), "an unusable entry yields no run");
        if (e.kind == JournalEntry::Kind::kDamaged) check(!e.why.empty(), "damage says why");
      }
      break;
    }
    case 1: {
      const auto rows = csv_parse(text);
      try {
        check_runs_table(rows, "runs.csv");
      } catch (const OutputError&) {
        break;
      }
      for (std::size_t r = 1; r < rows.size(); ++r) {
        for (const int c : {3, 4}) {
          std::int64_t v = -1;
          const std::string& f = rows[r][static_cast<std::size_t>(c)];
          const auto [p, ec] = std::from_chars(f.data(), f.data() + f.size(), v);
          check(ec == std::errc() && p == f.data() + f.size() && v >= 0, "accepted B and I are whole and >= 0");
        }
      }
      break;
    }
    default: {
      const auto nul = text.find('\0');
      const auto points = csv_parse(text.substr(0, nul));
      const auto manifest = csv_parse(nul == std::string_view::npos ? std::string_view() : text.substr(nul + 1));
      if (points.empty() || manifest.empty()) break;
      try {
        check_points_and_manifest("sweep", points, manifest);
      } catch (const CollateInputError&) {
      }
      break;
    }
  }
  return 0;
}
