#pragma once
// What extract and verify share: read the suspect, find its cover (a file or the registry), and
// read the mark under a key.

#include <nlohmann/json.hpp>

#include <optional>
#include <string>

#include "knotmark/knotmark.h"
#include "knotmark/registry.h"
#include "options.h"

namespace knotmark::app {

struct CoverSource {
  std::string original;  ///< a cover file, or
  std::string registry;  ///< a registry database
};
void add_cover_source(CLI::App& cmd, CoverSource& source);

struct Found {
  MarkOptions options;  ///< as given by the flags
  /// Where the cover's settings came from: the flags (--original, or a registry record that
  /// read no mark with its own settings but did with the flags), or the registry's record,
  /// which then wins over flags that differ.
  bool settings_from_registry = false;
  bool given_settings_ignored = false;
  Suspect suspect;
  Cover cover;
  std::optional<Extraction> extraction;  ///< empty: no valid mark under this key
  Error why_not{Errc::no_valid_mark, {}};
  std::optional<MarkEntry> mark;         ///< the registry's row for this payload, if any
};

/// The settings the slots were read with, for --json: bits, offset_range, mac_bits, from
/// ("flags" or "registry"), and the flags' settings under "ignored" when the record's differ.
nlohmann::json settings_json(const Found& found);

/// Errors: invalid_argument (flags), io_error / parse_error (key file, unreadable files), no_shape,
/// no_valid_mark when the registry knows no cover that shares primitives with the suspect.
/// `use`: what the caller does with the suspect afterwards (Suspect::read).
Result<Found> find_mark(const std::string& suspect_path, const CoverSource& source, const MarkFlags& flags,
                        SuspectUse use = SuspectUse::verify);

}  // namespace knotmark::app
