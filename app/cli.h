#pragma once
// What every command shares: exit codes, turning errors into them, and printing results.

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <functional>
#include <string>

#include "knotmark/result.h"

namespace knotmark::app {

/// The program's exit codes, documented in --help and the README.
enum Exit : int {
  exit_ok = 0,
  exit_usage = 1,
  exit_bad_input = 2,
  exit_no_capacity = 3,
  exit_no_mark = 4,
  exit_verification_failed = 5,
  exit_internal = 6,
  exit_write_failed = 7,
};

inline constexpr const char* exit_codes_help =
    "Exit codes: 0 ok, 1 usage error, 2 unreadable or invalid input, 3 not enough capacity for the\n"
    "message, 4 no valid mark found, 5 verification failed (geometry differs from the original),\n"
    "6 internal error, 7 the output or the registry could not be written (nothing was published\n"
    "without its registry record).";

int exit_code(Errc code) noexcept;

/// Prints an error to stderr (and as JSON on stdout when `json`), returns its exit code.
int report_error(const Error& error, bool json);

/// A command: its options live in the closure, run() is called after parsing.
using Runner = std::function<int()>;

void add_keygen(CLI::App& app, Runner& run);
void add_inspect(CLI::App& app, Runner& run);
void add_embed(CLI::App& app, Runner& run);
void add_extract(CLI::App& app, Runner& run);
void add_verify(CLI::App& app, Runner& run);
void add_batch(CLI::App& app, Runner& run);

/// Writes one JSON document (pretty when `pretty`) and a newline to stdout.
void print_json(const nlohmann::json& doc, bool pretty = true);

std::string hex(const void* data, std::size_t size);

}  // namespace knotmark::app
