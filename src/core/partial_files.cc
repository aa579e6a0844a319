#include "core/partial_files.h"

#include <array>
#include <atomic>
#include <cstring>

#include <unistd.h>

namespace waggle::core {
namespace {

// A slot is free (0), being filled (1) or holding a path (2). Only a holding
// slot is read by the signal handler; a slot is filled before it is marked.
struct Slot {
  std::atomic<int> state{0};
  char path[PartialFile::kPathMax];
};
static_assert(std::atomic<int>::is_always_lock_free, "read from a signal handler");

// Constant-initialised (no guard a signal handler could run into).
std::array<Slot, PartialFile::kSlots> g_slots;

}  // namespace

PartialFile::PartialFile(const std::string& path) {
  if (path.empty() || path.size() >= kPathMax) return;
  for (std::size_t k = 0; k < g_slots.size(); ++k) {
    int expect = 0;
    if (!g_slots[k].state.compare_exchange_strong(expect, 1)) continue;
    std::memcpy(g_slots[k].path, path.c_str(), path.size() + 1);
    g_slots[k].state.store(2, std::memory_order_release);
    slot_ = static_cast<int>(k);
    return;
  }
}

PartialFile& PartialFile::operator=(PartialFile&& o) noexcept {
  if (this != &o) {
    release();
    slot_ = o.slot_;
    o.slot_ = -1;
  }
  return *this;
}

void PartialFile::release() noexcept {
  if (slot_ < 0) return;
  g_slots[static_cast<std::size_t>(slot_)].state.store(0, std::memory_order_release);
  slot_ = -1;
}

void remove_partial_files_now() noexcept {
  for (Slot& s : g_slots) {
    if (s.state.load(std::memory_order_acquire) == 2) ::unlink(s.path);
  }
}

}  // namespace waggle::core
