#include "cli.h"

#include <iostream>

#include "terminal.h"

namespace knotmark::app {

int exit_code(Errc code) noexcept {
  switch (code) {
    case Errc::invalid_argument: return exit_usage;
    case Errc::io_error:
    case Errc::parse_error:
    case Errc::no_shape: return exit_bad_input;
    case Errc::no_capacity:
    case Errc::message_too_long:
    case Errc::low_redundancy: return exit_no_capacity;
    case Errc::no_valid_mark: return exit_no_mark;
    case Errc::verification_failed: return exit_verification_failed;
    case Errc::write_failed: return exit_write_failed;
    default: return exit_internal;
  }
}

int report_error(const Error& error, bool json) {
  std::cerr << "knotmark: " << visible(error.message) << '\n';
  if (json) print_json({{"ok", false}, {"error", to_string(error.code)}, {"message", error.message}});
  return exit_code(error.code);
}

void print_json(const nlohmann::json& doc, bool pretty) {
  std::cout << doc.dump(pretty ? 2 : -1, ' ', false, nlohmann::json::error_handler_t::replace) << '\n';
}

std::string hex(const void* data, std::size_t size) {
  static const char digits[] = "0123456789abcdef";
  std::string out;
  out.reserve(2 * size);
  for (std::size_t i = 0; i < size; ++i) {
    const auto byte = static_cast<const unsigned char*>(data)[i];
    out += digits[byte >> 4];
    out += digits[byte & 15];
  }
  return out;
}

}  // namespace knotmark::app
