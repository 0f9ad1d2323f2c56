#pragma once
// Internal to the file-level API: one marking attempt of a load, the in-memory mark, its
// exactness check, and (splice mode) the splice and OCCT's re-read of the marked text beside it.

#include <TopoDS_Shape.hxx>

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "brep/embed_model.h"
#include "brep/model.h"
#include "knotmark/brep.h"
#include "knotmark/knotmark.h"
#include "step/load.h"
#include "step/occt_reader.h"

namespace knotmark::step {

/// The splice: rewritten instances for the maps of the in-memory mark, checked against the text.
struct Spliced {
  std::string bytes;
  std::size_t rewritten = 0, appended = 0;
};

/// The primitives of a load that one marking attempt marks: all but those left unmarked (wet
/// paper: their slots keep the cover's knots and weights, which the decoder reads as erasures).
struct Marking {
  brep::Model model;                     ///< the marked primitives and their slots, in record order
  std::vector<std::uint64_t> entity_of;  ///< per primitive of `model`: its STEP entity #id
  std::vector<std::uint32_t> symbols;    ///< per slot of `model`
  std::vector<std::size_t> load_index;   ///< per primitive of `model`: its index in the load's model
  std::size_t slots_unmarked = 0;
};

/// The marking of `l` without its primitives flagged in `unmarked` (parallel to l.model's);
/// `symbols` has one per slot of the load's record.
Marking marking_without(const Loaded& l, const std::vector<bool>& unmarked, std::span<const std::uint32_t> symbols);

/// The load's text with the marking's primitives rewritten by the maps of `report`, after
/// checking that it is a true splice of the input and that each rewritten instance reads back
/// bit-exactly as marked. Needs the text (restore_text). Errors: those of the splice writer,
/// internal for a failed self-check.
Result<Spliced> splice(const Loaded& l, const Marking& marking, const EmbedReport& report);

/// The exactness figures of a check, accepted or not, for the summary.
Exactness exactness_of(const MarkCheck& c);

/// The marked text of an attempt and OCCT's plain read of it: what a user's read of the
/// published file gives (the same parser, transfer and healing as a read of the file).
struct Probed {
  Spliced spliced;
  ReadModel reread;
};

/// What one marking attempt leaves for the next, or for the output.
struct Attempt {
  std::optional<TopoDS_Shape> spare;  ///< an unmarked copy of the shape (the check's cover)
  std::vector<brep::FaceBlame> blame;  ///< the faces of the figure that failed
  std::optional<MarkCheck> check;      ///< set once the check ran
  std::optional<Probed> probed;        ///< the output and its re-read, when the attempt passed
};

/// One marking attempt: embed_model on `l.read.shape`, the exactness check against a copy taken
/// before, and (splice mode) the splice and OCCT's read of its text, whose topology must be the
/// cover's (OCCT's healing can read a marked face into another topology than the cover's, from
/// the file's data before healing that memory no longer holds, heal_check.h). The outcome is
/// decided in that order whatever runs when: a failed check wins over anything the re-read
/// finds. Releases the load's text once spliced. OCCT exceptions propagate (the caller guards).
Result<EmbedReport> mark_once(Loaded& l, const Marking& marking, const MarkOptions& options,
                              const std::filesystem::path& out, Attempt& at);

}  // namespace knotmark::step
