#pragma once
// The batch manifest: CSV rows input,output,message[,recipient], read from text.

#include <cstddef>
#include <string>
#include <string_view>
#include <vector>

#include "knotmark/result.h"

namespace knotmark::app {

/// One row as written in the manifest (paths not yet resolved).
struct ManifestRow {
  std::size_t row = 0;  ///< the line the row starts on (1-based), or the file's index in a folder
  std::string input, output, message, recipient;
};

/// Reads RFC 4180 CSV: quoted fields may hold commas, doubled quotes and line breaks. Skipped: a
/// UTF-8 byte order mark, a first row naming the columns ("input,..."), and blank lines and lines
/// starting with '#' between rows. Errors: parse_error naming the row (and its line).
Result<std::vector<ManifestRow>> parse_manifest(std::string_view text);

}  // namespace knotmark::app
