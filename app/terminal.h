#pragma once
// Text from files and users, made safe to print on a terminal.

#include <string>
#include <string_view>

namespace knotmark::app {

/// `text` with every control character shown as an escape: \n, \r, \t, \e, \xNN for other C0
/// bytes, DEL and bytes that are not UTF-8, \u{NNNN} for C1 controls, bidirectional overrides and
/// line separators. Printable UTF-8 passes unchanged. For human output; JSON escapes on its own.
std::string visible(std::string_view text);

}  // namespace knotmark::app
