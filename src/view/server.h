#pragma once
// The viewer's server (`waggle view FILE`): HTTP for the page, a WebSocket
// for the recording, on Boost.Beast. It serves exactly two paths: "/" (the
// page) and "/ws" (the recording's bytes in binary messages of at most
// kChunkBytes, then the text message {"done":true}; a live feed's first
// message is the text live_message()); "/favicon.ico" is 204 No Content;
// anything else is 404, any method but GET 405. Requests are read with Beast's limits (8 KiB of
// header, no body); each connection has its own thread, at most
// kMaxConnections at once (more are answered 503), and a socket idle for
// kIdleSeconds is closed. It binds to 127.0.0.1 unless told otherwise.

#include <atomic>
#include <condition_variable>
#include <cstddef>
#include <functional>
#include <mutex>
#include <string>
#include <string_view>

namespace waggle::view {

inline constexpr std::size_t kChunkBytes = 1u << 20;
inline constexpr int kMaxConnections = 16;
inline constexpr int kIdleSeconds = 30;

struct ServeOptions {
  std::string bind = "127.0.0.1";
  unsigned short port = 0;  // 0: a free port
  // Polled every 50 ms; serve() returns once it is true.
  const std::atomic<bool>* stop = nullptr;
  // Called once listening, with the page's URL.
  std::function<void(const std::string& url)> on_listening;
};

// What /ws streams: a recording's bytes, whole (a file) or growing (a live
// run: append() as the recorder writes, finish() at its end). A live feed
// also takes the page's commands, POSTed to /control ("pause", "resume",
// "step", "speed=X"; at most 64 bytes), which the run reads through
// paused(), take_step() and speed(). Thread-safe.
class Feed {
 public:
  static Feed whole(std::string bytes);
  static Feed live(double speed);
  Feed(Feed&& other) noexcept
      : bytes_(std::move(other.bytes_)), done_(other.done_), live_(other.live_), speed_(other.speed_) {}

  bool is_live() const { return live_; }
  void append(std::string_view bytes);
  void finish();  // no more bytes
  // Waits up to `ms` for bytes beyond `from` or the end; copies out up to
  // `max` of them. Returns false once finished and everything was read.
  bool read(std::size_t from, std::size_t max, std::string& out, int ms);

  // Commands; command() returns false for one it does not know.
  bool command(std::string_view text);
  bool paused() const;
  bool take_step();  // a pending "step", consumed
  double speed() const;
  // Waits up to `ms` for a command (the pacing loop's sleep).
  void wait_command(int ms);

 private:
  Feed() = default;
  mutable std::mutex m_;
  std::condition_variable cv_, commands_;
  std::string bytes_;
  bool done_ = false;
  bool live_ = false;
  bool paused_ = false;
  int steps_ = 0;
  double speed_ = 1.0;
};

// A live feed's first WebSocket message: {"live":true,"speed":X}, X the
// run's pace (simulated time over wall-clock time) as the shortest decimal
// that reads back as `speed` (16, 2.5).
std::string live_message(double speed);

// Serves the page and the feed until options.stop. Throws
// std::runtime_error naming the address when it cannot listen (a bad
// address, a port in use).
void serve(Feed& feed, const ServeOptions& options);

}  // namespace waggle::view
