#pragma once
// Files written under a temporary name ("x.partial") that an abrupt end of
// the process must not leave behind. A writer holds a PartialFile for its
// temporary path while it writes; remove_partial_files_now() unlinks every
// one still held, and is async-signal-safe (atomics and unlink(2) only), so a
// second Ctrl-C, which ends the process at once, removes them first.
//
// The table has kSlots fixed slots; a path longer than kPathMax or a full
// table is simply not registered (the writer's own clean-up still runs on
// every ordinary exit).

#include <cstddef>
#include <string>

namespace waggle::core {

class PartialFile {
 public:
  static constexpr std::size_t kSlots = 64;
  static constexpr std::size_t kPathMax = 4096;

  PartialFile() = default;
  explicit PartialFile(const std::string& path);
  ~PartialFile() { release(); }
  PartialFile(const PartialFile&) = delete;
  PartialFile& operator=(const PartialFile&) = delete;
  PartialFile(PartialFile&& o) noexcept : slot_(o.slot_) { o.slot_ = -1; }
  PartialFile& operator=(PartialFile&& o) noexcept;

  // Stops holding the path (after it was renamed into place or removed).
  void release() noexcept;
  bool held() const { return slot_ >= 0; }

 private:
  int slot_ = -1;
};

// Unlinks every path a PartialFile holds. Async-signal-safe.
void remove_partial_files_now() noexcept;

}  // namespace waggle::core
