#pragma once
// Counter fields declared once: a struct of std::uint64_t counters lists its
// fields in one constexpr table (name, member, where the field goes), and every
// writer, reader, sum and hash walks that table. A new counter is its member
// plus one table line; JSON, CSV, the journal and the sums follow.

#include <cstdint>
#include <string_view>

namespace waggle::core {

// Where a field appears besides the places that take every field (JSON, the
// journal, sums and means): flags of U64Field::in.
enum FieldUse : unsigned {
  kFieldAll = 0,
  kInRunsCsv = 1u << 0,  // a column of runs.csv
  // In the outcome hash only when non-zero: counters added after the golden
  // hashes were fixed, so runs that never use them keep their hashes.
  kHashedIfNonZero = 1u << 1,
  kNotHashed = 1u << 2,  // state at the end of a run (frames in flight), not an outcome
};

template <class S>
struct U64Field {
  std::string_view name;
  std::uint64_t S::*member;
  unsigned in = kFieldAll;

  bool has(FieldUse u) const { return (in & u) != 0; }
  std::uint64_t& of(S& s) const { return s.*member; }
  std::uint64_t of(const S& s) const { return s.*member; }
};

}  // namespace waggle::core
