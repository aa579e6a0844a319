#include "cli/interrupt.h"

#include <csignal>

#include <unistd.h>

#include "core/partial_files.h"

namespace waggle::cli {
namespace {

std::atomic<bool> g_stop{false};
static_assert(std::atomic<bool>::is_always_lock_free, "the flag is set from a signal handler");

constexpr std::string_view kRunsNotice =
    "\nwaggle: interrupted; abandoning the runs in flight and keeping the finished ones "
    "(interrupt again to quit at once)\n";
std::atomic<const std::string_view*> g_notice{&kRunsNotice};
static_assert(std::atomic<const std::string_view*>::is_always_lock_free, "read from a signal handler");

extern "C" void on_interrupt(int sig) {
  if (g_stop.exchange(true)) {
    // The second signal: the default action, now, without the files still
    // being written under their temporary names.
    core::remove_partial_files_now();
    std::signal(sig, SIG_DFL);
    std::raise(sig);
    return;
  }
  const std::string_view* notice = g_notice.load();
  // write(2) is async-signal-safe; a failed write has nowhere to be reported.
  [[maybe_unused]] const ssize_t n = ::write(STDERR_FILENO, notice->data(), notice->size());
}

}  // namespace

const std::atomic<bool>& install_interrupt_handler(const std::string_view* notice) {
  g_notice.store(notice != nullptr ? notice : &kRunsNotice);
  struct sigaction sa {};
  sa.sa_handler = on_interrupt;
  sigemptyset(&sa.sa_mask);
  sa.sa_flags = SA_RESTART;
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
  return g_stop;
}

std::string interrupted_message(std::size_t complete, std::size_t total, const std::string& kept) {
  std::string m = "interrupted: " + std::to_string(complete) + " of " + std::to_string(total) + " runs complete";
  if (!kept.empty()) m += "; " + kept;
  return m;
}

}  // namespace waggle::cli
