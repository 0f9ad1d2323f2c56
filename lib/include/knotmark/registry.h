#pragma once
// The registry: one SQLite file that remembers each cover (its record, so extraction works without
// the original file) and each mark issued from it (key id, recipient, payload, output hash).
// A mark is recorded as pending before its copy is published and confirmed after, so that no
// copy ever exists without its record (embed_file with a registry: knotmark/knotmark.h).
// Safe for several processes writing at once (WAL journal, busy timeout, one transaction a write).

#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "knotmark/record.h"
#include "knotmark/result.h"

namespace knotmark {

/// The record as bytes (CBOR) and back; the registry stores these. Errors: parse_error.
std::vector<std::uint8_t> serialize(const CoverRecord& record);
Result<CoverRecord> deserialize_record(std::span<const std::uint8_t> bytes);

struct CoverEntry {
  std::int64_t id = 0;
  Fingerprint fingerprint{};  ///< the cover fingerprint (hash of its primitives' fingerprints)
  std::string source_name;    ///< file name the cover was read from
  std::string source_hash;    ///< hex hash of that file's bytes
  CoverRecord record;
};

struct MarkEntry {
  std::int64_t id = 0;
  std::int64_t cover_id = 0;
  std::string key_id;
  std::string recipient;
  std::vector<std::uint8_t> payload;
  std::string output_name;
  std::string output_hash;
  std::string created;  ///< UTC, ISO 8601; filled by the registry
  /// Recorded before its copy was published and not yet confirmed: the copy may exist (a kill
  /// between publishing and confirming), so a pending mark is evidence like any other.
  bool pending = false;
};

/// A cover that shares primitives with a suspect, best first.
struct CoverMatch {
  std::int64_t cover_id = 0;
  std::size_t shared_primitives = 0;
  std::size_t cover_primitives = 0;
};

/// A similarity-invariant key of a net: its kind, degrees and pole counts (a closed direction's
/// repeated row left out, directions in canonical order). A suspect moved or rescaled as a whole
/// keeps these while every fingerprint changes, so covers can still be ranked by shared keys.
using StructureKey = std::int64_t;
StructureKey structure_key(PrimitiveKind kind, int degree_u, std::size_t poles_u, int degree_v = 0,
                           std::size_t poles_v = 0);
StructureKey structure_key(const PrimitiveRecord& primitive);

class Registry {
 public:
  /// Opens or creates the registry file; an older schema is migrated. Errors: io_error (not a
  /// knotmark registry, a newer schema, unreadable); such a file is left untouched.
  static Result<Registry> open(const std::filesystem::path& path);
  /// Opens a registry that must already exist, for a lookup: a mistyped path is an io_error, not
  /// a new empty registry. Errors: io_error (no such file, not a registry).
  static Result<Registry> open_existing(const std::filesystem::path& path);
  Registry(Registry&&) noexcept;
  Registry& operator=(Registry&&) noexcept;
  ~Registry();

  const std::filesystem::path& path() const noexcept;

  /// Stores a cover once; a cover already present (same fingerprint) returns its id.
  /// Errors: parse_error (its stored record is damaged), invalid_argument (stored with another
  /// slot table: other bits or offset range), write_failed.
  Result<std::int64_t> add_cover(const Fingerprint& fingerprint, const std::string& source_name,
                                 const std::string& source_hash, const CoverRecord& record);
  /// Errors: write_failed.
  Result<std::int64_t> add_mark(const MarkEntry& mark);
  /// A pending mark whose copy was published becomes issued. Errors: invalid_argument (no such
  /// pending mark), write_failed.
  Result<void> confirm_mark(std::int64_t id);
  /// A pending mark whose copy was never published is taken back. Errors: as confirm_mark.
  Result<void> remove_pending_mark(std::int64_t id);

  /// Covers ranked by how many of the suspect's primitive fingerprints they hold.
  Result<std::vector<CoverMatch>> find_covers(std::span<const Fingerprint> suspect, std::size_t limit = 3);
  /// Covers ranked by how many of the suspect's structure keys they hold (each key counted as
  /// often as both sides have it): the fallback when no fingerprint is shared.
  Result<std::vector<CoverMatch>> find_covers_by_structure(std::span<const StructureKey> suspect,
                                                           std::size_t limit = 3);
  /// Errors: invalid_argument for an unknown id, parse_error for a damaged row.
  Result<CoverEntry> cover(std::int64_t id);
  /// The marks issued from a cover under a key, newest first.
  Result<std::vector<MarkEntry>> marks(std::int64_t cover_id, const std::string& key_id);
  /// Whether a mark with this output hash is recorded (batch resume uses it).
  Result<bool> has_output(const std::string& output_hash);

 private:
  struct Impl;
  explicit Registry(std::unique_ptr<Impl> impl);
  static Result<Registry> open_with(const std::filesystem::path& path, int sqlite_flags);
  std::unique_ptr<Impl> impl_;
};

}  // namespace knotmark
