#include "options.h"

#include <charconv>

namespace knotmark::app {

void add_mark_flags(CLI::App& cmd, MarkFlags& flags, bool marking) {
  cmd.add_option("--key", flags.key_file, "Secret key file (from `knotmark keygen`)")->required();
  // Marking: the settings of the new mark. Reading: those of the cover read with --original (a
  // registry's record keeps the settings of its marks, and they are used instead).
  const char* against = marking ? "" : " (with --original: as given to the embed)";
  auto given = [&flags](const std::string&) { flags.settings_given = true; };
  cmd.add_option("--bits", flags.bits, std::string("Bits per slot, L") + against)
      ->check(CLI::Range(1, 16))->capture_default_str()->each(given);
  cmd.add_option("--offset-range", flags.offset_range,
                 std::string("Offsets MIN,MAX relative to the domain length (default 0.001,0.01)") + against)
      ->each(given);
  cmd.add_option("--mac-bits", flags.mac_bits, std::string("Truncated MAC length in bits") + against)
      ->check(CLI::Range(32, 128))->capture_default_str()->each(given);
  if (marking) {
    cmd.add_option("--min-redundancy", flags.min_redundancy,
                   "Share of slots whose loss the mark must survive")
        ->check(CLI::Range(0.0, 0.99))->capture_default_str();
    cmd.add_flag("--accept-low-redundancy", flags.accept_low_redundancy,
                 "Embed even when the mark survives fewer losses than --min-redundancy");
  }
  cmd.add_flag("--json", flags.json, "Print the result as JSON on stdout");
}

Result<MarkOptions> mark_options(const MarkFlags& flags) {
  MarkOptions options;
  options.settings.bits = flags.bits;
  options.settings.mac_bits = flags.mac_bits;
  options.settings.min_redundancy = flags.min_redundancy;
  options.accept_low_redundancy = flags.accept_low_redundancy;
  if (!flags.offset_range.empty()) {
    const auto comma = flags.offset_range.find(',');
    const std::string lo = flags.offset_range.substr(0, comma);
    const std::string hi = comma == std::string::npos ? "" : flags.offset_range.substr(comma + 1);
    double min = 0, max = 0;
    const auto a = std::from_chars(lo.data(), lo.data() + lo.size(), min);
    const auto b = std::from_chars(hi.data(), hi.data() + hi.size(), max);
    if (comma == std::string::npos || a.ec != std::errc() || b.ec != std::errc() ||
        a.ptr != lo.data() + lo.size() || b.ptr != hi.data() + hi.size() || !(0 < min && min < max && max < 0.5))
      return fail(Errc::invalid_argument,
                  "--offset-range wants MIN,MAX with 0 < MIN < MAX < 0.5, got '" + flags.offset_range + "'");
    options.settings.min_rel = min;
    options.settings.max_rel = max;
  }
  return options;
}

Result<SecretKey> load_key(const MarkFlags& flags) { return read_key_file(flags.key_file); }

}  // namespace knotmark::app
