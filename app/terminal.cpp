#include "terminal.h"

#include <cstdint>
#include <cstdio>

namespace knotmark::app {

namespace {

// The code point of the UTF-8 sequence at text[i] and its length; length 0 when not UTF-8.
std::pair<char32_t, std::size_t> decode(std::string_view text, std::size_t i) {
  const auto byte = [&](std::size_t k) { return static_cast<std::uint8_t>(text[k]); };
  const std::uint8_t c = byte(i);
  const std::size_t length = c < 0x80 ? 1 : (c >> 5) == 0x6 ? 2 : (c >> 4) == 0xe ? 3 : (c >> 3) == 0x1e ? 4 : 0;
  if (length == 0 || i + length > text.size()) return {0, 0};
  char32_t code = length == 1 ? c : c & (0x7f >> length);
  for (std::size_t k = 1; k < length; ++k) {
    if ((byte(i + k) >> 6) != 0x2) return {0, 0};
    code = code << 6 | (byte(i + k) & 0x3f);
  }
  static constexpr char32_t shortest[] = {0, 0, 0x80, 0x800, 0x10000};
  if (code < shortest[length] || code > 0x10ffff || (code >= 0xd800 && code <= 0xdfff)) return {0, 0};
  return {code, length};
}

// C1 controls, bidirectional marks, embeddings, overrides and isolates (they reorder what
// follows on the screen), and the Unicode line and paragraph separators.
bool hidden_format(char32_t c) {
  return (c >= 0x80 && c <= 0x9f) || c == 0x200e || c == 0x200f || (c >= 0x2028 && c <= 0x202e) ||
         (c >= 0x2066 && c <= 0x2069);
}

}  // namespace

std::string visible(std::string_view text) {
  std::string out;
  out.reserve(text.size());
  char escape[16];
  for (std::size_t i = 0; i < text.size();) {
    const auto [code, length] = decode(text, i);
    if (length == 0 || code < 0x20 || code == 0x7f) {
      const char c = text[i];
      if (c == '\n') out += "\\n";
      else if (c == '\r') out += "\\r";
      else if (c == '\t') out += "\\t";
      else if (c == '\x1b') out += "\\e";
      else {
        std::snprintf(escape, sizeof escape, "\\x%02X", unsigned(static_cast<std::uint8_t>(c)));
        out += escape;
      }
      ++i;
      continue;
    }
    if (hidden_format(code)) {
      std::snprintf(escape, sizeof escape, "\\u{%04X}", unsigned(code));
      out += escape;
    } else {
      out.append(text.substr(i, length));
    }
    i += length;
  }
  return out;
}

}  // namespace knotmark::app
