#pragma once
// The viewer's page (src/view/page/: index.html, viewer.css, viewer.js),
// embedded into the binary at build time by src/view/embed.cmake. The page
// holds two placeholders inside its <script id="waggle-recording"> element:
// left as they are, the page fetches the recording from the server's /ws
// WebSocket; replaced by the recording in base64 (export_page), it is a
// self-contained file.

#include <string>
#include <string_view>

namespace waggle::view {

extern const std::string_view kPageHtml;

// The page with `recording` embedded (base64), for `waggle view --export`.
std::string export_page(std::string_view recording);

}  // namespace waggle::view
