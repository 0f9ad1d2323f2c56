// embed_file: the wet-paper loop of marking attempts over one load, the re-read check of what
// will be published, and publication, with the registry's pending, publish, confirm protocol.
#include <algorithm>
#include <optional>
#include <string>
#include <vector>

#include "brep/carry_over.h"
#include "brep/occt_guard.h"
#include "codec/erasure_budget.h"
#include "knotmark/knotmark.h"
#include "knotmark/registry.h"
#include "step/atomic_file.h"
#include "step/load.h"
#include "step/mark_attempt.h"
#include "step/occt_reader.h"
#include "step/suspect_access.h"

namespace knotmark {

namespace fs = std::filesystem;

namespace {

/// At most this many markings of one file (the first, and re-marks with more slots left unmarked).
constexpr int max_marking_attempts = 4;

/// Refuses a mark whose unmarked slots the code could not lose with the caller's margin: beyond
/// the guaranteed erasures always, below min_redundancy unless low redundancy is accepted. The
/// message says why those slots are unmarked: their faces, with `reasons`.
Result<void> afford_unmarked(std::size_t unmarked, std::size_t slots, const Robustness& full, const CodecParams& params,
                             const std::vector<std::string>& reasons) {
  auto budget = codec::erasure_budget(unmarked, slots, full, params);
  if (!budget) return Unexpected(budget.error());
  if (budget->verdict == codec::ErasureVerdict::allowed) return {};
  std::string why;
  for (const std::string& r : reasons) why += "; " + r;
  const std::string head = std::to_string(unmarked) + " of " + std::to_string(slots) +
                           " slots would be left unmarked (their faces fail the exactness check when marked" + why + ")";
  if (budget->verdict == codec::ErasureVerdict::beyond_guarantee)
    return fail(Errc::low_redundancy, head + ", more than the " + std::to_string(budget->guaranteed) +
                                          " the code can lose for this message; try a shorter message or another key");
  return fail(Errc::low_redundancy, head + ": the mark would then survive the loss of " +
                                        std::to_string(budget->random_left) + " more slots, fewer than the " +
                                        std::to_string(budget->required) + " required (min_redundancy); pass "
                                        "--accept-low-redundancy, a shorter message or another key");
}

/// A marked copy made and checked, not yet published.
struct Prepared {
  EmbedSummary summary;
  std::string bytes;
};

step::AtomicWriteOptions publishing(const fs::path& in, const MarkOptions& options) {
  return {in, options.replace_in_place, options.protected_files};
}

/// Everything embed_file does before it writes: read, mark, check, splice, re-read.
Result<Prepared> prepare_mark(const fs::path& in, const fs::path& out, std::span<const std::uint8_t> payload,
                              const SecretKey& key, const MarkOptions& options) {
  if (auto ok = validate(options.settings); !ok) return Unexpected(ok.error());
  const bool reexport = options.mode == MarkOptions::Mode::reexport;
  const OffsetCode code = options.settings.offset_code();
  const CodecParams params = options.settings.codec_params(options.accept_low_redundancy);
  auto loaded = step::load(in, code, reexport);
  if (!loaded) return Unexpected(loaded.error());
  step::Loaded& l = *loaded;
  const CoverRecord& record = l.model.survey.record;
  if (record.slots.empty())
    return fail(Errc::no_capacity, in.string() + ": no B-spline surface or curve that can carry a mark");

  EmbedSummary summary;
  summary.cover = step::cover_of(l, in, options.settings);
  summary.bytes_in = l.file.bytes().size();  // before an attempt releases the text
  summary.slots = record.slots.size();
  auto robustness = knotmark::robustness(summary.slots, payload.size(), params);
  if (!robustness) return Unexpected(robustness.error());
  summary.robustness = *robustness;
  auto symbols = encode(payload, key, summary.cover.fingerprint, summary.slots, params);
  if (!symbols) return Unexpected(symbols.error());

  // Wet paper: when a figure of the check fails on some faces, the primitives that changed those
  // faces are left unmarked (the decoder reads their slots as erasures) and the file is marked
  // again from a fresh read, a bounded number of times, while the code can still lose those slots.
  std::vector<bool> unmarked(l.model.primitives.size(), false);
  step::Marking marking;
  auto marked = Result<EmbedReport>(fail(Errc::internal, "not marked"));
  std::optional<TopoDS_Shape> spare;  // an unmarked copy of the shape, for the next attempt
  std::optional<step::Probed> probed;  // the text of the last attempt and its re-read, when it passed
  for (int attempt = 0;; ++attempt) {
    if (attempt > 0) {
      // The failed attempt changed the shape in place: continue on the unmarked copy taken before
      // it (the XDE document shares its geometry with the read shape: re-export reads again).
      std::optional<brep::Model> moved;
      if (spare && !reexport) {
        auto carried = occt::guarded("carrying the model over", [&]() -> Result<std::optional<brep::Model>> {
          return brep::carried_over(l.model, l.read.shape, *spare);
        });
        if (!carried) return Unexpected(carried.error());
        moved = std::move(*carried);
      }
      if (moved) {
        l.read.shape = *spare;
        l.model = std::move(*moved);
        if (auto ok = step::restore_text(l, in); !ok) return Unexpected(ok.error());
      } else {
        auto again = step::load(in, code, reexport);
        if (!again) return Unexpected(again.error());
        if (again->model.survey.record.slots.size() != record.slots.size())
          return fail(Errc::internal, in.string() + ": a second read found other slots");
        l = std::move(*again);
      }
    }
    marking = step::marking_without(l, unmarked, *symbols);
    step::Attempt at;
    spare.reset();
    marked = occt::guarded("marking the shape", [&] { return step::mark_once(l, marking, options, out, at); });
    spare = std::move(at.spare);
    if (at.check) summary.check = step::exactness_of(*at.check);
    probed = std::move(at.probed);
    const std::optional<MarkCheck>& last_check = at.check;
    const std::vector<brep::FaceBlame>& blame = at.blame;
    if (marked || !last_check || blame.empty()) break;
    // Only the figures that failed are blamed: validity, else the drift beyond its allowance, or
    // the topology of the re-read (only probed after a passing check); a failure of another
    // figure (a deviation, a raised tolerance) is not attributed to faces.
    const bool geometry_failed = last_check->valid_before && !last_check->valid_after;
    if (!geometry_failed && !last_check->geometry_passed()) break;
    std::size_t newly = 0;
    for (const brep::FaceBlame& b : blame) {
      if ((b.kind == brep::FaceBlame::Kind::invalid) != geometry_failed) continue;
      std::size_t slots_here = 0;
      for (std::size_t p : b.primitives) {
        if (p >= marking.load_index.size()) continue;
        const std::size_t original = marking.load_index[p];
        if (unmarked[original]) continue;
        unmarked[original] = true;
        for (const SlotRecord& s : record.slots) slots_here += s.primitive == original;
      }
      if (slots_here == 0) continue;
      newly += slots_here;
      summary.unmarked_reasons.push_back(std::to_string(slots_here) + (slots_here == 1 ? " slot: " : " slots: ") + b.why);
    }
    if (newly == 0 || attempt + 1 >= max_marking_attempts)
      return fail(Errc::internal, marked.error().message +
                                      (newly == 0 ? "" : " (after " + std::to_string(attempt + 1) + " attempts leaving slots unmarked)"));
    const std::size_t unmarked_slots = step::marking_without(l, unmarked, *symbols).slots_unmarked;
    if (auto ok = afford_unmarked(unmarked_slots, summary.slots, summary.robustness, params, summary.unmarked_reasons); !ok)
      return Unexpected(ok.error());
  }
  if (!marked) return Unexpected(marked.error());
  summary.slots_unmarked = marking.slots_unmarked;
  summary.robustness = codec::less_erasures(summary.robustness, marking.slots_unmarked);

  step::Spliced written;
  std::optional<step::ReadModel> reread;  // OCCT's read of `written`, when the probe made one
  if (reexport) {
    // The whole model written again through XDE; nothing textual to compare it with, so it is
    // always re-read before it is published.
    auto bytes = step::write_document(l.read, step::scratch_path(fs::absolute(out).parent_path(), "xde.step"));
    if (!bytes) return Unexpected(bytes.error());
    written.bytes = std::move(*bytes);
  } else if (probed) {
    written = std::move(probed->spliced);
    reread = std::move(probed->reread);
  } else {
    if (auto ok = step::restore_text(l, in); !ok) return Unexpected(ok.error());
    auto spliced = step::splice(l, marking, *marked);
    if (!spliced) return Unexpected(spliced.error());
    written = std::move(*spliced);
  }
  summary.instances_rewritten = written.rewritten;
  summary.instances_appended = written.appended;
  summary.bytes_out = written.bytes.size();
  summary.output_hash = step::hex_hash(written.bytes);

  if (options.verify_reread || reexport) {
    // Extract from what we are about to publish, before it is published: from the probe's read
    // of these very bytes when there is one (a second read would give the same model), else
    // from a read of them.
    if (!reread) {
      auto read = step::read_step_text(written.bytes, out.string());
      if (!read) return Unexpected(read.error());
      reread = std::move(*read);
    }
    auto suspect = SuspectAccess::make(std::move(*reread));
    auto extraction = suspect ? extract(*suspect, summary.cover, key) : Result<Extraction>(Unexpected(suspect.error()));
    if (!extraction || !std::equal(payload.begin(), payload.end(), extraction->decoded.payload.begin(),
                                   extraction->decoded.payload.end()))
      return fail(Errc::internal, "re-reading the marked file did not give the message back" +
                                      (extraction ? std::string() : ": " + extraction.error().message));
    summary.reread_verified = true;
  }
  return Prepared{std::move(summary), std::move(written.bytes)};
}

}  // namespace

Result<EmbedSummary> embed_file(const fs::path& in, const fs::path& out, std::span<const std::uint8_t> payload,
                                const SecretKey& key, const MarkOptions& options) {
  const step::AtomicWriteOptions writing = publishing(in, options);
  // Refused before any work what the write would refuse at the end.
  if (auto ok = step::check_output_target(out, writing); !ok) return Unexpected(ok.error());
  auto prepared = prepare_mark(in, out, payload, key, options);
  if (!prepared) return Unexpected(prepared.error());
  if (auto ok = step::write_file_atomically(out, prepared->bytes, writing); !ok) return Unexpected(ok.error());
  return std::move(prepared->summary);
}

Result<EmbedSummary> embed_file(const fs::path& in, const fs::path& out, std::span<const std::uint8_t> payload,
                                const SecretKey& key, Registry& registry, const std::string& recipient,
                                const MarkOptions& options) {
  step::AtomicWriteOptions writing = publishing(in, options);
  for (const char* suffix : {"", "-wal", "-shm", "-journal"})
    writing.protected_files.push_back({registry.path().string() + suffix, "registry"});
  // Refused before any work what the write would refuse at the end.
  if (auto ok = step::check_output_target(out, writing); !ok) return Unexpected(ok.error());
  auto prepared = prepare_mark(in, out, payload, key, options);
  if (!prepared) return Unexpected(prepared.error());
  EmbedSummary& summary = prepared->summary;

  // Pending first, then the copy, then the confirmation: a copy never exists without its record.
  const Cover& cover = summary.cover;
  auto cover_id = registry.add_cover(cover.fingerprint, cover.source_name, cover.source_hash, cover.record);
  if (!cover_id) return Unexpected(cover_id.error());
  MarkEntry entry{0, *cover_id, key_id(key), recipient, {payload.begin(), payload.end()}, out.string(), summary.output_hash, {}, true};
  auto mark_id = registry.add_mark(entry);
  if (!mark_id) return Unexpected(mark_id.error());
  if (auto ok = step::write_file_atomically(out, prepared->bytes, writing); !ok) {
    (void)registry.remove_pending_mark(*mark_id);  // left pending if this fails too: a row without a copy
    return Unexpected(ok.error());
  }
  if (auto ok = registry.confirm_mark(*mark_id); !ok)
    return fail(Errc::write_failed, out.string() + " is published and its mark " + std::to_string(*mark_id) +
                                        " recorded as pending, but confirming it failed: " + ok.error().message);
  summary.cover_id = *cover_id;
  summary.mark_id = *mark_id;
  return std::move(summary);
}

}  // namespace knotmark
