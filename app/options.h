#pragma once
// Options that several commands share: key, mark parameters, output format.

#include <CLI/CLI.hpp>

#include <optional>
#include <string>

#include "knotmark/key.h"
#include "knotmark/knotmark.h"

namespace knotmark::app {

struct MarkFlags {
  std::string key_file;
  int bits = 8;
  std::string offset_range;  ///< "MIN,MAX", relative to the domain length
  int mac_bits = 64;
  double min_redundancy = 0.25;
  bool accept_low_redundancy = false;
  bool json = false;
  bool settings_given = false;  ///< --bits, --offset-range or --mac-bits was given
};

/// Adds --key, --bits, --offset-range, --mac-bits, --json; `marking` adds the embed-only flags.
void add_mark_flags(CLI::App& cmd, MarkFlags& flags, bool marking);

/// Errors: invalid_argument (bad range), io_error / parse_error (key file).
Result<MarkOptions> mark_options(const MarkFlags& flags);
Result<SecretKey> load_key(const MarkFlags& flags);

}  // namespace knotmark::app
