#pragma once
// Internal to the file-level API: a STEP file read once, its text (for the splice) and its shape
// (for the in-memory mark and its checks), with the record of the primitives both can mark.

#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "brep/model.h"
#include "knotmark/knotmark.h"
#include "step/mark_text.h"
#include "step/occt_reader.h"
#include "step/part21.h"
#include "step/references.h"

namespace knotmark::step {

/// The BLAKE2b-256 of `bytes` in hex: a cover's source hash and a mark's output hash.
std::string hex_hash(std::string_view bytes);

/// A STEP file read once: its text, its shape and the primitives that can be marked in both.
struct Loaded {
  Part21File file;                      ///< empty while released (release_text)
  References refs;                      ///< of `file`, for eligibility and for the splice
  ReadModel read;
  brep::Model model;                    ///< only the primitives whose entity we can rewrite
  std::vector<std::uint64_t> entity_of; ///< per primitive of `model`: its STEP entity #id
  std::string hash;
  bool text_released = false;
};

/// Reads `path` (with the XDE document when `xde`), surveys its shape and keeps the primitives
/// the splice can rewrite, with the unmarked nets and face prints of their record. Errors: those
/// of the text's scan and OCCT's read, and of brep::discover.
Result<Loaded> load(const std::filesystem::path& path, const OffsetCode& code, bool xde = false);

/// Drops the primitives that the splice cannot rewrite alone, keeping slot order, and fills
/// `l.entity_of` (spliceable.cpp). Needs the text and the read's entity maps.
void keep_spliceable(Loaded& l);

/// Frees the load's text, its instance index and its references (about four times the file's
/// size), which after the load only the splice reads: a marking attempt releases them once its
/// splice is made, before OCCT's re-read of the marked text allocates its own model.
void release_text(Loaded& l);

/// The load's text again, from the file, for a further attempt's splice. Errors: io_error (the
/// file cannot be read, or its bytes are no longer those loaded), parse_error as load.
Result<void> restore_text(Loaded& l, const std::filesystem::path& path);

/// The cover a load describes: its record, the record's fingerprint, the file's name and hash.
Cover cover_of(const Loaded& l, const std::filesystem::path& path, const MarkSettings& settings);

}  // namespace knotmark::step
