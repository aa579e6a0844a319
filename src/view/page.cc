#include "view/page.h"

#include <stdexcept>

namespace waggle::view {

std::string export_page(std::string_view recording) {
  static constexpr std::string_view kMarker = "/*WAGGLE_DATA*/";
  static constexpr char kAlphabet[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  const std::size_t at = kPageHtml.find(kMarker);
  if (at == std::string_view::npos) throw std::logic_error("the viewer's page has no data placeholder");
  std::string b64;
  b64.reserve((recording.size() + 2) / 3 * 4);
  std::size_t i = 0;
  for (; i + 2 < recording.size(); i += 3) {
    const auto n = static_cast<unsigned>(static_cast<unsigned char>(recording[i])) << 16 |
                   static_cast<unsigned>(static_cast<unsigned char>(recording[i + 1])) << 8 |
                   static_cast<unsigned char>(recording[i + 2]);
    b64 += kAlphabet[n >> 18];
    b64 += kAlphabet[(n >> 12) & 63];
    b64 += kAlphabet[(n >> 6) & 63];
    b64 += kAlphabet[n & 63];
  }
  if (i < recording.size()) {
    unsigned n = static_cast<unsigned>(static_cast<unsigned char>(recording[i])) << 16;
    if (i + 1 < recording.size()) n |= static_cast<unsigned>(static_cast<unsigned char>(recording[i + 1])) << 8;
    b64 += kAlphabet[n >> 18];
    b64 += kAlphabet[(n >> 12) & 63];
    b64 += i + 1 < recording.size() ? kAlphabet[(n >> 6) & 63] : '=';
    b64 += '=';
  }
  std::string page;
  page.reserve(kPageHtml.size() + b64.size());
  page.append(kPageHtml.substr(0, at));
  page.append(b64);
  page.append(kPageHtml.substr(at + kMarker.size()));
  return page;
}

}  // namespace waggle::view
