#pragma once
// The viewer's server (`waggle view FILE`): HTTP for the page, a WebSocket
// for the recording, on Boost.Beast. It serves exactly two paths: "/" (the
// page) and "/ws" (the recording's bytes in binary messages of at most
// kChunkBytes, then the text message {"done":true}); anything else is 404,
// any method but GET 405. Requests are read with Beast's limits (8 KiB of
// header, no body); each connection has its own thread, at most
// kMaxConnections at once (more are answered 503), and a socket idle for
// kIdleSeconds is closed. It binds to 127.0.0.1 unless told otherwise.

#include <atomic>
#include <cstddef>
#include <functional>
#include <string>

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

// Serves the page and `recording` until options.stop. Throws
// std::runtime_error naming the address when it cannot listen (a bad
// address, a port in use).
void serve(const std::string& recording, const ServeOptions& options);

}  // namespace waggle::view
