#pragma once
// Interrupts (SIGINT, SIGTERM) during commands that run replications. The
// first signal asks the command to stop: runs not started are skipped, runs
// in flight are abandoned at their next tick (their partial trace and pcap
// files removed), finished runs keep their files, and the command says which
// runs are complete and exits with kInterruptedExit. A second signal ends the
// process at once (the default action, re-raised).

#include <atomic>
#include <cstddef>
#include <string>
#include <string_view>
#include <vector>

namespace waggle::cli {

inline constexpr int kInterruptedExit = 130;  // 128 + SIGINT, as shells report it

// Installs the handlers (idempotent) and returns the flag they set. The
// first signal writes `notice` to stderr (it must outlive the process: a
// constant); by default, that the runs in flight are abandoned.
const std::atomic<bool>& install_interrupt_handler(const std::string_view* notice = nullptr);

// The message for an interrupted command: `complete` of `total` runs finished,
// and where they are (empty `kept` when nothing is kept).
std::string interrupted_message(std::size_t complete, std::size_t total, const std::string& kept);

}  // namespace waggle::cli
