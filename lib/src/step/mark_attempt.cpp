// One marking attempt: the in-memory mark of the load's shape, its exactness check, and the
// splice of the file's text with OCCT's re-read of it, beside the check when a core is idle.
#include "step/mark_attempt.h"

#include <algorithm>
#include <chrono>
#include <functional>
#include <future>
#include <map>
#if defined(__GLIBC__)
#include <malloc.h>  // malloc_trim
#endif

#include "brep/heal_check.h"
#include "brep/parallel.h"
#include "step/mark_text.h"
#include "step/part21.h"
#include "step/splice.h"

namespace knotmark::step {

namespace {

/// Gives the pages of freed heap memory back to the system. glibc keeps what a thread frees in
/// that thread's arena, where only that arena's allocations reuse it: the re-read on a helper
/// thread allocates in another arena, so what the main thread freed before (the cover's read,
/// the check's analyzers) would otherwise stay resident beside it and add to the peak.
void return_free_pages() {
#ifdef __GLIBC__
  ::malloc_trim(0);
#endif
}

/// Area and volume drift is accepted up to 1e-10, or up to twice what the adaptive
/// integrator itself wanders on the cover between two requested precisions: on some trimmed
/// B-spline faces OCCT's integrator cannot resolve 1e-10, while the pointwise deviations (by
/// evaluation, projection and along every boundary) prove the shape unchanged to 1e-12.
constexpr double noise_allowance = 2.0;

bool accepted(const MarkCheck& c) {
  auto within = [](double drift, double noise) { return drift <= 1e-10 || drift <= noise_allowance * noise; };
  return c.geometry_passed() && within(c.area_drift_rel, c.area_noise_rel) && within(c.volume_drift_rel, c.volume_noise_rel);
}

}  // namespace

Marking marking_without(const Loaded& l, const std::vector<bool>& unmarked, std::span<const std::uint32_t> symbols) {
  const brep::Model& m = l.model;
  Marking out;
  out.model.survey.skipped = m.survey.skipped;
  out.model.survey.record.model_size = m.survey.record.model_size;
  std::vector<std::size_t> new_index(m.primitives.size(), SIZE_MAX);
  for (std::size_t i = 0; i < m.primitives.size(); ++i) {
    if (unmarked[i]) continue;
    new_index[i] = out.model.primitives.size();
    out.model.primitives.push_back(m.primitives[i]);
    out.model.survey.record.primitives.push_back(m.survey.record.primitives[i]);
    out.entity_of.push_back(l.entity_of[i]);
    out.load_index.push_back(i);
  }
  for (std::size_t k = 0; k < m.survey.record.slots.size(); ++k) {
    const SlotRecord& s = m.survey.record.slots[k];
    if (new_index[s.primitive] == SIZE_MAX) {
      ++out.slots_unmarked;
      continue;
    }
    out.model.survey.record.slots.push_back({s.kind, new_index[s.primitive]});
    (s.kind == SlotKind::curve ? out.model.survey.curve_slots : out.model.survey.surface_slots) += 1;
    out.symbols.push_back(symbols[k]);
  }
  return out;
}

Result<Spliced> splice(const Loaded& l, const Marking& marking, const EmbedReport& report) {
  std::map<std::uint64_t, EntityMaps> surfaces;
  std::map<std::uint64_t, MobiusMap> curves;
  const CoverRecord& record = marking.model.survey.record;
  for (std::size_t k = 0; k < record.slots.size(); ++k) {
    const SlotRecord& slot = record.slots[k];
    const std::uint64_t id = marking.entity_of[slot.primitive];
    if (slot.kind == SlotKind::curve) curves[id] = report.maps[k];
    else if (slot.kind == SlotKind::surface_u) surfaces[id].u = report.maps[k];
    else surfaces[id].v = report.maps[k];
  }
  SpliceWriter writer(l.file);
  auto text = mark_text(l.file, l.refs, surfaces, curves, writer);
  if (!text) return Unexpected(text.error());
  auto bytes = writer.write();
  if (!bytes) return Unexpected(bytes.error());

  // Check our own work on the text we are about to write: a true splice of the input, and every
  // rewritten primitive reads back bit-exactly as marked.
  auto out = scan(*bytes);
  if (!out) return fail(Errc::internal, "the marked text does not scan: " + out.error().message);
  auto diff = check_splice(l.file, *out);
  if (!diff) return fail(Errc::internal, "the marked text is no clean splice: " + diff.error().message);
  for (const RewrittenEntity& r : text->rewritten)
    if (auto ok = expect_values(*out, r.original.id, r.original, r.edit); !ok)
      return fail(Errc::internal, "a rewritten instance does not read back as marked: " + ok.error().message);
  return Spliced{std::move(*bytes), diff->changed.size(), diff->appended.size()};
}

Exactness exactness_of(const MarkCheck& c) {
  return {c.valid_after,
          std::max({c.max_eval_deviation_rel, c.max_projection_deviation_rel, c.max_boundary_deviation_rel}),
          c.area_drift_rel, c.volume_drift_rel, accepted(c), c.summary()};
}

Result<EmbedReport> mark_once(Loaded& l, const Marking& marking, const MarkOptions& options, const std::filesystem::path& out,
                              Attempt& at) {
  // The cover of the check, which only reads it: unmarked, it is also the next attempt's shape.
  auto cover_shape = deep_copy(l.read.shape);
  if (!cover_shape) return Unexpected(cover_shape.error());
  at.spare = *cover_shape;
  auto report = brep::embed_model(marking.model, l.read.shape, marking.symbols, options.settings.offset_code());
  if (!report) return Unexpected(report.error());
  const bool reexport = options.mode == MarkOptions::Mode::reexport;
  // The splice needs only the report and the load's text; it is made first, so that the text can
  // be released before the check's analyzers and the re-read, the two largest allocations of an
  // embed after the cover's read. Its outcome is looked at after the check's.
  std::optional<Result<Spliced>> spliced;
  if (!reexport) {
    spliced = splice(l, marking, *report);
    release_text(l);
  }
  // The re-read needs only the marked text. With an idle core (brep::Helpers) the check runs on a
  // helper thread and the re-read here, beside it, from the point where the check's analyzers are
  // freed (after_validity; the integrals and comparisons that follow allocate little): the two
  // largest allocations of an embed after the cover's read then do not overlap, and the re-read
  // reuses the memory this thread freed (glibc keeps what a thread frees in that thread's arena).
  // Without one, the re-read runs after the check. Either way the results are the same and are
  // looked at in the same order: a failed check wins over anything the re-read finds.
  //
  // Thread safety (OCCT 7.6 forbids two STEP translations at once, not a translation beside
  // geometry work): the re-read is the process's only translation while it runs (the cover's
  // read is over; re-export, whose XDE transfer and writer share the read's document, stays
  // sequential), and it builds its own shapes from its own text. The check reads the cover copy
  // and the marked shape, which the translation never sees, and its OCCT parts (BRepCheck_Analyzer,
  // BRepGProp, BRepLib_CheckCurveOnSurface, Extrema and GeomAPI projections, BinTools writing
  // face signatures to memory) keep their state in their own objects: none of them reads or sets
  // the translator's process-wide state (Interface_Static,
  // StepData_GlobalFactors, UnitsMethods, the Standard_Strtod pool, Message::DefaultMessenger).
  // Checked on the installed 7.6.3 toolkits with `nm -D --undefined-only`: TKMath, TKG2d, TKG3d,
  // TKGeomBase, TKBRep (BinTools), TKGeomAlgo and TKTopAlgo import none of them except Strtod,
  // called only by GeomTools::GetReal (text BRep reading) and TKernel's string-to-real helpers
  // (TCollection_AsciiString::RealValue, Bnd_Box/gp_Trsf::InitFromJson), which the check never
  // uses; the messenger is imported by TKShHealing and TKXSBase, which only the translator runs.
  // Handles are counted atomically. The re-read reads only the spliced bytes, which nothing
  // writes while it runs; the check writes only its result and `at.blame`, read after it ends.
  const bool probe = spliced && *spliced;
  std::optional<Result<ReadModel>> read;
  auto reread = [&] { read = read_step_text((*spliced)->bytes, out.string()); };
  auto run_check = [&](const std::function<void()>& after_validity) {
    return brep::check_marked_model(*cover_shape, l.read.shape, marking.model, report->maps, &at.blame,
                                    AreaIntegrator::paired, after_validity);
  };
  std::optional<Result<MarkCheck>> check;
  std::optional<brep::Helpers> helper;
  if (probe) helper.emplace(1);
  if (helper && helper->count()) {
    return_free_pages();  // what the cover's read freed here, before the helper's arena grows
    std::promise<void> validity_decided;
    auto checking = std::async(std::launch::async, [&] {
      bool signalled = false;  // written by this thread only
      auto decided = [&] {
        if (!signalled) validity_decided.set_value();
        signalled = true;
      };
      try {
        // The analyzers' pages, in this thread's arena, go back before the re-read allocates.
        auto c = run_check([&] { return_free_pages(); decided(); });
        decided();  // a check that ended before its integrals
        return c;
      } catch (...) {
        decided();
        throw;
      }
    });
    validity_decided.get_future().wait();
    if (checking.wait_for(std::chrono::seconds(0)) != std::future_status::ready) reread();
    check = checking.get();
  } else {
    check = run_check({});
  }
  if (!*check) return Unexpected(check->error());
  at.check = **check;
  if (!accepted(**check)) return fail(Errc::internal, "the marked shape failed its exactness check: " + (*check)->summary());
  if (reexport) return report;
  if (!*spliced) return Unexpected(spliced->error());
  if (!read) reread();
  if (!*read) return Unexpected(read->error());
  at.blame = brep::reread_topology_blame(*cover_shape, l.read.shape, (*read)->shape, marking.model);
  if (!at.blame.empty())
    return fail(Errc::internal, "OCCT's read of the marked file heals " + std::to_string(at.blame.size()) +
                                    " marked face(s) otherwise than the cover's: " + at.blame.front().why);
  at.probed = Probed{std::move(**spliced), std::move(**read)};
  return report;
}

}  // namespace knotmark::step
