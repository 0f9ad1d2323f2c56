#pragma once
// A byte-preserving ISO 10303-21 (STEP Part 21) scanner. No library keeps byte positions of
// entity instances, which the splice writer needs, so this one is ours. No OCCT header here:
// it is fuzzed and tested on its own.
//
// scan() checks the whole file's syntax (tokens, nesting, sections) without building trees and
// records every instance's byte range; parse_instance() builds the parameter tree of one
// instance on demand.

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>
#include <unordered_map>
#include <vector>

#include "knotmark/result.h"

namespace knotmark::step {

/// A half-open byte range [begin, end) in the file.
struct ByteRange {
  std::size_t begin = 0;
  std::size_t end = 0;
  std::size_t size() const noexcept { return end - begin; }
};

/// One entity instance `#id = ... ;` as found by the scanner.
struct InstanceRecord {
  std::uint64_t id = 0;
  ByteRange text;            ///< from '#' to ';' inclusive
  ByteRange body;            ///< after '=' and blanks, up to (excluding) the ';'
  std::uint32_t section = 0; ///< index into Part21File::data_sections()
  bool complex = false;      ///< `( A(..) B(..) )`
};

/// One DATA section: `DATA;` (or `DATA(...);`) up to and including `ENDSEC;`.
struct DataSection {
  ByteRange text;            ///< from 'DATA' to the ';' after ENDSEC
  std::size_t header_end = 0;    ///< one past the ';' of `DATA...;`
  std::size_t endsec_begin = 0;  ///< where the keyword ENDSEC starts
};

/// The parameter tree of an instance. Ranges point into the file's bytes.
struct Param {
  enum class Kind : std::uint8_t {
    list, real, integer, string, enumeration, ref, omitted /* $ */, derived /* * */, typed, binary
  };
  Kind kind = Kind::omitted;
  ByteRange text;            ///< the token or the whole list / typed parameter
  double real = 0.0;         ///< kind real (integers also set it)
  std::int64_t integer = 0;  ///< kind integer
  std::uint64_t ref = 0;     ///< kind ref: the instance id
  std::string_view name;     ///< enumeration without dots, typed keyword, raw string without quotes
  std::vector<Param> items;  ///< list items; for typed, the single argument
};

/// One record `NAME(params)`; a complex instance has several, a simple one has one.
struct Record {
  std::string_view name;
  ByteRange text;            ///< from the name to the closing ')'
  ByteRange params_text;     ///< inside the parentheses
  std::vector<Param> params;
};

struct ParsedInstance {
  std::uint64_t id = 0;
  bool complex = false;
  std::vector<Record> records;
  /// The record called `name`, or nullptr.
  const Record* find(std::string_view name) const noexcept;
};

/// A scanned Part 21 file: its bytes and where everything is. Movable, not copied casually.
class Part21File {
 public:
  const std::string& bytes() const noexcept { return bytes_; }
  ByteRange header() const noexcept { return header_; }  ///< `HEADER;` .. `ENDSEC;`
  const std::vector<DataSection>& data_sections() const noexcept { return sections_; }
  const std::vector<InstanceRecord>& instances() const noexcept { return instances_; }
  /// One past the ';' of `END-ISO-10303-21;`; bytes after it are the tail (kept as they are).
  std::size_t end_marker_end() const noexcept { return end_marker_end_; }
  std::uint64_t max_id() const noexcept { return max_id_; }
  /// "\r\n" if the file's first line break is one, else "\n".
  std::string_view newline() const noexcept { return crlf_ ? "\r\n" : "\n"; }

  const InstanceRecord* find(std::uint64_t id) const noexcept;
  std::string_view text(ByteRange r) const noexcept { return std::string_view(bytes_).substr(r.begin, r.size()); }
  std::string_view text(const InstanceRecord& i) const noexcept { return text(i.text); }
  /// The first keyword of the body: the entity type of a simple instance, "" for a complex one.
  std::string_view type_name(const InstanceRecord& i) const noexcept;
  /// "line L, column C" (1-based, columns in bytes) of a byte offset.
  std::string position(std::size_t offset) const;

 private:
  friend Result<Part21File> scan(std::string bytes);
  static constexpr std::uint32_t no_instance = 0xFFFFFFFFu;
  std::string bytes_;
  ByteRange header_;
  std::vector<DataSection> sections_;
  std::vector<InstanceRecord> instances_;
  /// id -> position in instances_: a flat table when ids are dense (the usual case, and 3x
  /// faster to build than a hash map on a 50 MB file), else a hash map.
  std::vector<std::uint32_t> dense_index_;
  std::unordered_map<std::uint64_t, std::uint32_t> sparse_index_;
  Result<void> build_index();
  std::size_t end_marker_end_ = 0;
  std::uint64_t max_id_ = 0;
  bool crlf_ = false;
};

/// Scans a whole file. Errors: parse_error with "line L, column C" and one of the stable message
/// starts "empty file", "not a STEP file", "truncated file", "syntax error", "duplicate entity id",
/// "missing ENDSEC", "missing END-ISO-10303-21".
[[nodiscard]] Result<Part21File> scan(std::string bytes);

/// Reads then scans. Errors: io_error (missing, a directory, unreadable), then as scan().
[[nodiscard]] Result<Part21File> scan_file(const std::filesystem::path& path);

/// Reads a whole regular file as bytes; a FIFO, socket or device is refused before anything is
/// read from it (it could block forever). Errors: io_error.
[[nodiscard]] Result<std::string> read_bytes(const std::filesystem::path& path);

/// The parameter tree of one instance of `file`. Errors: parse_error (cannot happen for an
/// instance of a successful scan, but kept for text that did not come from scan()).
[[nodiscard]] Result<ParsedInstance> parse_instance(const Part21File& file, const InstanceRecord& instance);

/// Checks that `text` is exactly one entity instance `#id = ...;` (blanks and comments around
/// it allowed) and returns its id. Errors: parse_error.
[[nodiscard]] Result<std::uint64_t> scan_instance_text(std::string_view text);

/// Parses a real or integer token as written in Part 21 (`1.`, `1.E-05`, `-2`), bit-exactly as
/// strtod would. Returns false on anything else.
bool parse_real(std::string_view token, double& out) noexcept;

}  // namespace knotmark::step
