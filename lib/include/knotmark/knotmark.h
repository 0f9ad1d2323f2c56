#pragma once
// The file-level API: inspect, embed, extract and verify STEP files. OCCT works underneath; this
// header includes none of it. Shape-level work for OCCT applications: knotmark/brep.h.

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "knotmark/codec.h"
#include "knotmark/key.h"
#include "knotmark/math.h"
#include "knotmark/record.h"
#include "knotmark/result.h"
#include "knotmark/settings.h"

namespace knotmark {

class Registry;  // knotmark/registry.h

/// A file that an output must never replace, and what it is ("key file", "registry", ...).
struct ProtectedFile {
  std::filesystem::path path;
  std::string what;
};

/// The choices of one call. Extraction and verification take the mark's settings from the cover
/// record instead: `settings` are those of a new mark (embed_file, read_cover, inspect_file).
struct MarkOptions {
  MarkSettings settings;
  bool accept_low_redundancy = false;  ///< embed even when the mark survives less than settings.min_redundancy
  enum class Mode { splice, reexport } mode = Mode::splice;
  bool verify_reread = false;     ///< also re-read the written file with OCCT and extract from it
  bool replace_in_place = false;  ///< allow output == input (still an atomic rename)
  /// Files the output must never replace (the program passes its key file); an existing output
  /// that is not a STEP file is refused as well, so these are a second guard.
  std::vector<ProtectedFile> protected_files;
};

/// Hex BLAKE2b-256 of a file's bytes. Errors: io_error.
Result<std::string> file_hash(const std::filesystem::path& path);

/// What a STEP file holds, for `knotmark inspect`.
struct Inspection {
  std::string schema, originating_system, preprocessor, length_unit;
  std::size_t bytes = 0, instances = 0, products = 0, assembly_usages = 0;
  std::size_t faces = 0, edges = 0;
  std::map<std::string, std::size_t> faces_by_surface;  ///< "bspline", "plane", "cylinder", ...
  std::size_t surface_slots = 0, curve_slots = 0;
  std::map<std::string, std::size_t> skipped_by_reason;
  Capacity capacity;  ///< at the given options' robustness
};

/// Every file function checks the text before OCCT reads it: text that would crash OCCT's reader,
/// absurd magnitudes and, in a cover, B-spline data OCCT would drop are parse_error naming the
/// entity; a FIFO or device is io_error (docs/step-text.md, "Checks before OCCT").
/// Errors: io_error, parse_error, no_shape.
Result<Inspection> inspect_file(const std::filesystem::path& path, const MarkOptions& options = {});

/// The original model as extraction needs it.
struct Cover {
  CoverRecord record;
  CoverFingerprint fingerprint{};
  std::string source_name;  ///< file name
  std::string source_hash;  ///< hex BLAKE2b-256 of the file's bytes
};

/// The cover as embed_file saw it: pass the settings of the embed (the offset range decides which
/// reference knots can carry a slot); its record keeps them. Errors: invalid_argument (settings),
/// io_error, parse_error, no_shape.
Result<Cover> read_cover(const std::filesystem::path& path, const MarkOptions& options = {});

/// The exactness figures of a mark, relative to the model size (bounding-box diagonal).
struct Exactness {
  bool valid = false;            ///< BRepCheck_Analyzer on the marked shape
  double max_deviation_rel = 0;  ///< max over sampled points, by evaluation and by projection
  double area_drift_rel = 0, volume_drift_rel = 0;
  bool passed = false;           ///< every figure within its bound (docs/brep.md)
  std::string summary;
};

struct EmbedSummary {
  Cover cover;
  std::size_t slots = 0;
  Robustness robustness;            ///< with the unmarked slots counted as lost
  /// Slots left unmarked (wet paper) because their faces failed the exactness check when marked;
  /// the decoder reads them as erasures. One reason per face, e.g. "2 slots: face 25 invalid when
  /// marked (SelfIntersectingWire)".
  std::size_t slots_unmarked = 0;
  std::vector<std::string> unmarked_reasons;
  Exactness check;                  ///< of the in-memory mark
  std::size_t instances_rewritten = 0;
  std::size_t instances_appended = 0;
  std::size_t bytes_in = 0, bytes_out = 0;
  std::string output_hash;          ///< hex BLAKE2b-256 of the written file
  bool reread_verified = false;     ///< set when options.verify_reread
  std::int64_t cover_id = 0, mark_id = 0;  ///< the registry's rows, when recorded in one
};

/// Marks `in` into `out` (written atomically; `in` is never modified). `out` is checked before
/// any work: it must not be the input (unless replace_in_place), a protected file, a directory,
/// FIFO or device, nor an existing file that is not STEP. Errors: invalid_argument (such an
/// output), io_error, parse_error, no_shape, no_capacity, message_too_long, low_redundancy,
/// write_failed, internal (a check of our own work failed); on every error nothing is written.
Result<EmbedSummary> embed_file(const std::filesystem::path& in, const std::filesystem::path& out,
                                std::span<const std::uint8_t> payload, const SecretKey& key,
                                const MarkOptions& options = {});

/// embed_file, and the cover and the mark recorded in `registry` for `recipient`: the mark is
/// recorded as pending, the copy published, then the mark confirmed, so that no copy exists
/// without its record (a kill leaves at worst a pending mark, with or without its copy). The
/// registry's files are protected outputs. Errors: as embed_file, and the registry's add_cover
/// and add_mark errors (nothing written); write_failed after publishing when the confirmation
/// failed (the copy stays, recorded as pending).
Result<EmbedSummary> embed_file(const std::filesystem::path& in, const std::filesystem::path& out,
                                std::span<const std::uint8_t> payload, const SecretKey& key, Registry& registry,
                                const std::string& recipient, const MarkOptions& options = {});

/// What a suspect is read for: `verify` also keeps each face's STEP entity id (compare_geometry
/// names faces by it); `extract` keeps the shape only (read_slots and extract need no more).
enum class SuspectUse { extract, verify };

/// A suspect file read once, for matching against a registry and for extraction.
class Suspect {
 public:
  /// Errors: io_error, parse_error, no_shape.
  static Result<Suspect> read(const std::filesystem::path& path, SuspectUse use = SuspectUse::verify);
  Suspect(Suspect&&) noexcept;
  Suspect& operator=(Suspect&&) noexcept;
  ~Suspect();

  /// The control-net fingerprints of the suspect's B-spline primitives.
  const std::vector<Fingerprint>& fingerprints() const noexcept;
  /// The similarity-invariant structure keys of the same nets (registry lookup of a moved or
  /// rescaled suspect: Registry::find_covers_by_structure).
  const std::vector<std::int64_t>& structure_keys() const noexcept;

 private:
  struct Impl;
  explicit Suspect(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
  friend struct SuspectAccess;
};

/// What one slot of the cover read in the suspect.
struct SlotEvidence {
  std::optional<std::uint32_t> symbol;  ///< empty: erased
  std::string erasure;                  ///< why it was erased ("missing", "unchanged", ...)
  double offset_rel = 0;
  double residual = 0;
};

struct Extraction {
  Decoded decoded;                     ///< payload and what the code made of each slot
  std::vector<SlotEvidence> evidence;  ///< per slot, in the cover's slot order
};

/// Reads every slot of the cover in the suspect (no key needed), with the settings of the cover's
/// record. Errors: invalid_argument (the record's settings), internal.
Result<std::vector<SlotEvidence>> read_slots(const Suspect& suspect, const Cover& cover);

/// Decodes with the settings of the cover's record. Errors: no_valid_mark (wrong key, wrong cover,
/// unmarked, too much damage), invalid_argument (the record's settings), internal.
Result<Extraction> extract(const Suspect& suspect, const Cover& cover, const SecretKey& key);

/// What became of one face of the cover in the suspect (docs/brep.md, "Face prints").
enum class FaceVerdict : std::uint8_t {
  identical,        ///< same surface, same parameterization, same boundary
  reparameterized,  ///< the same point set under other parameters (the mark's Möbius maps)
  modified,         ///< a face at the same place (same boundary, or same surface) that differs
  missing,          ///< no face of the suspect there
  added,            ///< a suspect face that the cover lacks
};
const char* to_string(FaceVerdict verdict) noexcept;  ///< "identical", "reparameterized", ...

struct FaceComparison {
  std::optional<std::size_t> cover_face;    ///< index into Cover::record.faces; empty: added
  std::optional<std::size_t> suspect_face;  ///< the suspect's face in exploration order; empty: missing
  SurfaceKind kind = SurfaceKind::other;    ///< the cover face's (the suspect face's when added)
  FaceVerdict verdict = FaceVerdict::identical;
  std::uint64_t cover_entity = 0, suspect_entity = 0;  ///< STEP #id of the face's surface (0: none)
  std::string why;  ///< what differs, for a verdict other than identical
};

struct FaceCounts {
  std::size_t identical = 0, reparameterized = 0, modified = 0, missing = 0, added = 0;
  bool same() const noexcept { return modified == 0 && missing == 0 && added == 0; }
};

/// The similarity that registered a suspect moved or rescaled as a whole onto its cover:
/// x_suspect = scale · R · x_cover + translation, R the rotation by `angle_deg` about `axis`.
struct Registration {
  double scale = 1.0;
  double angle_deg = 0.0;
  std::array<double, 3> axis{0, 0, 1};  ///< unit
  std::array<double, 3> translation{};
};

/// How a suspect's geometry compares with the cover's: the mark may only reparameterize.
struct GeometryComparison {
  // B-spline primitives (surfaces and edge curves) by control net:
  std::size_t identical = 0;        ///< same control net, same knots and weights
  std::size_t reparameterized = 0;  ///< same control net, knots and weights a Möbius image
  std::size_t modified = 0;         ///< same control net, knots or weights no Möbius map explains
  std::size_t missing = 0;          ///< a cover primitive the suspect lacks
  std::size_t added = 0;            ///< a suspect primitive the cover lacks
  /// Every face, by face print; false when the cover record holds none (written before them).
  bool faces_compared = false;
  FaceCounts faces;
  std::vector<FaceComparison> face_list;  ///< every cover face in record order, then the added ones
  /// Set when the suspect was moved or rescaled as a whole: its faces were compared after this
  /// registration was undone (found by the net matching of extraction).
  std::optional<Registration> registration;
  bool same_geometry() const noexcept {
    return modified == 0 && missing == 0 && added == 0 && (!faces_compared || faces.same());
  }
};

/// Precondition: `suspect` read with SuspectUse::verify (else its faces carry no entity ids).
/// Reads the slots with the settings of the cover's record. Errors: invalid_argument (those
/// settings), internal.
Result<GeometryComparison> compare_geometry(const Suspect& suspect, const Cover& cover);

}  // namespace knotmark
