// The file-level API (knotmark.h; verify's geometry comparison is in verify.cpp): one read of a
// STEP file gives its text (for the splice) and its shape (for the in-memory mark and its
// checks); both are marked with the same maps.
#include <BRep_Tool.hxx>
#include <Geom_BSplineCurve.hxx>
#include <Geom_BSplineSurface.hxx>
#include <NCollection_DataMap.hxx>
#include <TopTools_ShapeMapHasher.hxx>
#include <GeomAbs_SurfaceType.hxx>
#include <BRepAdaptor_Surface.hxx>
#include <TopExp.hxx>
#include <TopExp_Explorer.hxx>
#include <TopTools_IndexedMapOfShape.hxx>
#include <TopoDS.hxx>

#include <sodium.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <functional>
#include <future>
#include <map>
#include <optional>
#include <set>
#if defined(__GLIBC__)
#include <malloc.h>  // malloc_trim
#endif

#include "brep/embed_model.h"
#include "brep/face_print.h"
#include "brep/heal_check.h"
#include "brep/model.h"
#include "brep/parallel.h"
#include "brep/occt_guard.h"
#include "knotmark/brep.h"
#include "knotmark/knotmark.h"
#include "knotmark/registry.h"
#include "step/atomic_file.h"
#include "step/mark_text.h"
#include "step/occt_reader.h"
#include "step/part21.h"
#include "step/splice.h"
#include "step/suspect_access.h"

namespace knotmark {

MarkOptions normalised(MarkOptions options) {
  options.codec.symbol_bits = options.code.bits;  // one knob for the bits per slot
  return options;
}

namespace {

namespace fs = std::filesystem;

std::string hex_hash(std::string_view bytes) {
  unsigned char digest[32];
  crypto_generichash(digest, sizeof digest, reinterpret_cast<const unsigned char*>(bytes.data()), bytes.size(),
                     nullptr, 0);
  static const char digits[] = "0123456789abcdef";
  std::string out;
  for (unsigned char b : digest) out += {digits[b >> 4], digits[b & 15]};
  return out;
}

CoverFingerprint fingerprint_of(const CoverRecord& record) {
  std::vector<Fingerprint> prints;
  prints.reserve(record.primitives.size());
  for (const PrimitiveRecord& p : record.primitives) prints.push_back(p.fingerprint);
  return cover_fingerprint(prints);
}

/// A STEP file read once: its text, its shape and the primitives that can be marked in both.
struct Loaded {
  step::Part21File file;                ///< empty while released (release_text)
  step::References refs;                ///< of `file`, for eligibility and for the splice
  step::ReadModel read;
  brep::Model model;                    ///< only the primitives whose entity we can rewrite
  std::vector<std::uint64_t> entity_of; ///< per primitive of `model`: its STEP entity #id
  std::string hash;
  bool text_released = false;
};

/// Frees the load's text, its instance index and its references (about four times the file's
/// size), which after the load only the splice reads: a marking attempt releases them once its
/// splice is made, before OCCT's re-read of the marked text allocates its own model.
void release_text(Loaded& l) {
  // Moved out and destroyed: a move assignment from an empty file would keep the text's buffer
  // (libstdc++'s std::string keeps its capacity when the source is short).
  { const step::Part21File released = std::move(l.file); }
  l.file = step::Part21File{};
  l.refs = step::References(l.file);  // of the empty file: no referrers
  l.text_released = true;
}

/// The load's text again, from the file, for a further attempt's splice. Errors: io_error (the
/// file cannot be read, or its bytes are no longer those loaded), parse_error as load.
Result<void> restore_text(Loaded& l, const fs::path& path) {
  if (!l.text_released) return {};
  auto bytes = step::read_bytes(path);
  if (!bytes) return Unexpected(bytes.error());
  if (hex_hash(*bytes) != l.hash) return fail(Errc::io_error, path.string() + ": changed while it was being marked");
  auto file = step::scan(std::move(*bytes));
  if (!file) return fail(file.error().code, path.string() + ": " + file.error().message);
  l.file = std::move(*file);
  l.refs = step::References(l.file);
  l.text_released = false;
  return {};
}

/// Gives the pages of freed heap memory back to the system. glibc keeps what a thread frees in
/// that thread's arena, where only that arena's allocations reuse it: the re-read on a helper
/// thread allocates in another arena, so what the main thread freed before (the cover's read,
/// the check's analyzers) would otherwise stay resident beside it and add to the peak.
void return_free_pages() {
#ifdef __GLIBC__
  ::malloc_trim(0);
#endif
}

std::uint64_t entity_id(const step::ReadModel& read, const brep::Primitive& p) {
  if (p.kind == PrimitiveKind::surface) {
    for (const TopoDS_Face& f : p.faces)
      if (const int* id = read.face_surface_id.Seek(step::topology_key(f))) return std::uint64_t(*id);
  } else {
    for (const TopoDS_Edge& e : p.edges)
      if (const int* id = read.edge_curve_id.Seek(step::topology_key(e))) return std::uint64_t(*id);
  }
  return 0;
}

// The surface entity of the primitive, or of a face along one of its edges, that has a collapsed
// side and no pcurve (step::singular_without_pcurves); 0 when there is none.
std::uint64_t singular_face_surface(const Loaded& l, const brep::Primitive& p, std::map<std::uint64_t, bool>& known) {
  std::vector<TopoDS_Face> faces = p.faces;
  if (p.kind == PrimitiveKind::curve)
    for (const brep::EdgeUse& u : p.uses) faces.push_back(u.face);
  for (const TopoDS_Face& f : faces)
    if (const int* id = l.read.face_surface_id.Seek(step::topology_key(f))) {
      auto it = known.find(std::uint64_t(*id));
      if (it == known.end())
        it = known.emplace(std::uint64_t(*id), step::singular_without_pcurves(l.file, l.refs, std::uint64_t(*id))).first;
      if (it->second) return it->first;
    }
  return 0;
}

// Drops the primitives that the splice cannot rewrite alone (no entity, an entity shared with
// another primitive, or one whose users depend on its parameterization), keeping slot order.
// Both modes use the same primitives, so that a cover reads the same record whatever the mode.
void keep_spliceable(Loaded& l) {
  const step::References& refs = l.refs;
  brep::Model& m = l.model;
  std::vector<std::size_t> new_index(m.primitives.size(), SIZE_MAX);
  brep::Model kept;
  kept.survey.skipped = m.survey.skipped;
  kept.survey.record.model_size = m.survey.record.model_size;
  std::set<std::uint64_t> used;
  std::map<std::uint64_t, bool> singular;  // surface entity -> singular_without_pcurves
  for (std::size_t i = 0; i < m.primitives.size(); ++i) {
    const brep::Primitive& p = m.primitives[i];
    const PrimitiveRecord& pr = m.survey.record.primitives[i];
    const std::uint64_t id = entity_id(l.read, p);
    const bool surface = p.kind == PrimitiveKind::surface;
    std::string why;
    if (id == 0) why = "no STEP entity of its own";
    else if (!used.insert(id).second) why = "entity #" + std::to_string(id) + " shared with another primitive";
    else if (auto ok = step::splice_eligible(l.file, refs, id, surface ? step::BsplineKind::surface : step::BsplineKind::curve,
                                             pr.u, surface ? &pr.v : nullptr); !ok)
      why = ok.error().message;
    else if (const std::uint64_t s = singular_face_surface(l, p, singular))
      why = "#" + std::to_string(s) + ": a side collapsed to a point and no pcurve (OCCT's reader projects onto it)";
    if (!why.empty()) {
      kept.survey.skipped.push_back({(surface ? "surface: " : "curve: ") + why, SkipReason::not_spliceable});
      continue;
    }
    new_index[i] = kept.primitives.size();
    kept.primitives.push_back(p);
    kept.survey.record.primitives.push_back(pr);
    l.entity_of.push_back(id);
  }
  for (const SlotRecord& s : m.survey.record.slots) {
    if (new_index[s.primitive] == SIZE_MAX) continue;
    kept.survey.record.slots.push_back({s.kind, new_index[s.primitive]});
    (s.kind == SlotKind::curve ? kept.survey.curve_slots : kept.survey.surface_slots) += 1;
  }
  m = std::move(kept);
}

// Every B-spline net that carries no slot (and is no copy of a slotted net), with what verify
// needs to find it again in a rounded or moved suspect: structure, sample poles, anchor.
void note_unmarked_nets(Loaded& l) {
  CoverRecord& record = l.model.survey.record;
  std::set<Fingerprint> marked;
  for (const PrimitiveRecord& p : record.primitives) marked.insert(p.fingerprint);
  const brep::StegoNets nets = brep::all_nets(l.read.shape);
  auto note = [&](const brep::NetPrint& print, PrimitiveKind kind, std::array<std::uint32_t, 4> structure,
                  const std::array<double, 3>& anchor) {
    if (!marked.count(print.fingerprint)) record.unmarked_nets.push_back({print.fingerprint, kind, structure, print.samples, anchor});
  };
  for (std::size_t i = 0; i < nets.surfaces.size(); ++i) {
    const Geom_BSplineSurface& s = *nets.surfaces[i];
    const brep::RepeatedRows rep = brep::repeated_rows(s);
    note(brep::print_surface(s, record.model_size), PrimitiveKind::surface,
         {std::uint32_t(s.UDegree()), std::uint32_t(s.NbUPoles() - int(rep.u)), std::uint32_t(s.VDegree()),
          std::uint32_t(s.NbVPoles() - int(rep.v))},
         nets.anchors[i]);
  }
  for (std::size_t i = 0; i < nets.curves.size(); ++i) {
    const Geom_BSplineCurve& c = *nets.curves[i];
    note(brep::print_curve(c, record.model_size), PrimitiveKind::curve,
         {std::uint32_t(c.Degree()), std::uint32_t(c.NbPoles()), 0, 0}, nets.anchors[nets.surfaces.size() + i]);
  }
  std::sort(record.unmarked_nets.begin(), record.unmarked_nets.end(),
            [](const NetRecord& a, const NetRecord& b) { return a.fingerprint < b.fingerprint; });
}

// One print per face TShape, with its surface's STEP #id and the primitive that carries its slots.
void note_face_prints(Loaded& l) {
  CoverRecord& record = l.model.survey.record;
  std::map<const TopoDS_TShape*, std::uint32_t> primitive_of;
  for (std::size_t i = 0; i < l.model.primitives.size(); ++i)
    for (const TopoDS_Face& f : l.model.primitives[i].faces) primitive_of.emplace(f.TShape().get(), std::uint32_t(i));
  std::vector<FacePrint> faces;
  for (brep::PrintedFace& f : brep::print_faces(l.read.shape, record.model_size)) {
    if (const int* id = l.read.face_surface_id.Seek(step::topology_key(f.face))) f.print.entity = std::uint64_t(*id);
    if (auto it = primitive_of.find(f.face.TShape().get()); it != primitive_of.end()) {
      f.print.primitive = it->second;
      f.print.parameter_values.clear();  // its slots judge its parameters (judge_same_face)
    }
    faces.push_back(std::move(f.print));
  }
  record.faces = std::move(faces);
}

Result<Loaded> load(const fs::path& path, const OffsetCode& code, bool xde = false) {
  auto bytes = step::read_bytes(path);
  if (!bytes) return Unexpected(bytes.error());
  std::string hash = hex_hash(*bytes);
  auto file = step::scan(std::move(*bytes));
  if (!file) return fail(file.error().code, path.string() + ": " + file.error().message);
  auto read = step::read_step(path, xde);
  if (!read) return Unexpected(read.error());
  return occt::guarded("surveying the model", [&]() -> Result<Loaded> {
    auto model = brep::discover(read->shape, code);
    if (!model) return Unexpected(model.error());
    step::References refs(*file);
    Loaded l{std::move(*file), std::move(refs), std::move(*read), std::move(*model), {}, std::move(hash)};
    keep_spliceable(l);
    note_unmarked_nets(l);
    note_face_prints(l);
    // The entity maps served the three steps above; nothing reads them after the load.
    l.read.face_surface_id.Clear();
    l.read.edge_curve_id.Clear();
    return l;
  });
}

Cover cover_of(const Loaded& l, const fs::path& path) {
  return {l.model.survey.record, fingerprint_of(l.model.survey.record), path.filename().string(), l.hash};
}

std::string surface_kind(const TopoDS_Face& face) {
  switch (BRepAdaptor_Surface(face, Standard_False).GetType()) {
    case GeomAbs_Plane: return "plane";
    case GeomAbs_Cylinder: return "cylinder";
    case GeomAbs_Cone: return "cone";
    case GeomAbs_Sphere: return "sphere";
    case GeomAbs_Torus: return "torus";
    case GeomAbs_BezierSurface: return "bezier";
    case GeomAbs_BSplineSurface: return "bspline";
    case GeomAbs_SurfaceOfRevolution: return "revolution";
    case GeomAbs_SurfaceOfExtrusion: return "extrusion";
    case GeomAbs_OffsetSurface: return "offset";
    default: return "other";
  }
}

std::size_t count_type(const step::Part21File& file, std::string_view type) {
  std::size_t n = 0;
  for (const auto& inst : file.instances()) n += file.type_name(inst) == type;
  return n;
}

// The splice: rewritten instances for the maps of the in-memory mark, checked against the text.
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
  std::map<std::uint64_t, step::EntityMaps> surfaces;
  std::map<std::uint64_t, MobiusMap> curves;
  const CoverRecord& record = marking.model.survey.record;
  for (std::size_t k = 0; k < record.slots.size(); ++k) {
    const SlotRecord& slot = record.slots[k];
    const std::uint64_t id = marking.entity_of[slot.primitive];
    if (slot.kind == SlotKind::curve) curves[id] = report.maps[k];
    else if (slot.kind == SlotKind::surface_u) surfaces[id].u = report.maps[k];
    else surfaces[id].v = report.maps[k];
  }
  step::SpliceWriter writer(l.file);
  auto text = step::mark_text(l.file, l.refs, surfaces, curves, writer);
  if (!text) return Unexpected(text.error());
  auto bytes = writer.write();
  if (!bytes) return Unexpected(bytes.error());

  // Check our own work on the text we are about to write: a true splice of the input, and every
  // rewritten primitive reads back bit-exactly as marked.
  auto out = step::scan(*bytes);
  if (!out) return fail(Errc::internal, "the marked text does not scan: " + out.error().message);
  auto diff = step::check_splice(l.file, *out);
  if (!diff) return fail(Errc::internal, "the marked text is no clean splice: " + diff.error().message);
  for (const step::RewrittenEntity& r : text->rewritten)
    if (auto ok = step::expect_values(*out, r.original.id, r.original, r.edit); !ok)
      return fail(Errc::internal, "a rewritten instance does not read back as marked: " + ok.error().message);
  return Spliced{std::move(*bytes), diff->changed.size(), diff->appended.size()};
}

/// `from`'s model carried over to `to`, a deep copy of `from` (BinTools keeps every sub-shape,
/// its order and the sharing): each face, edge and edge use becomes the sub-shape at the same place
/// of `to`, each surface and curve handle the copy's. Nullopt when the copy does not correspond.
/// A re-mark after a failed attempt starts from such a copy, taken before the attempt, instead of
/// reading and surveying the file again.
std::optional<brep::Model> carried_over(const brep::Model& model, const TopoDS_Shape& from, const TopoDS_Shape& to) {
  TopTools_IndexedMapOfShape faces_from, faces_to, edges_from, edges_to;
  TopExp::MapShapes(from, TopAbs_FACE, faces_from);
  TopExp::MapShapes(to, TopAbs_FACE, faces_to);
  TopExp::MapShapes(from, TopAbs_EDGE, edges_from);
  TopExp::MapShapes(to, TopAbs_EDGE, edges_to);
  if (faces_from.Extent() != faces_to.Extent() || edges_from.Extent() != edges_to.Extent()) return std::nullopt;
  // Unlocated faces by TShape; edges as located in an unlocated face (or unlocated), by their
  // TShape and location, both sides explored in the same order.
  std::map<const TopoDS_TShape*, TopoDS_Shape> face_of;
  NCollection_DataMap<TopoDS_Shape, TopoDS_Shape, TopTools_ShapeMapHasher> edge_of;
  for (int i = 1; i <= edges_from.Extent(); ++i)
    edge_of.Bind(edges_from(i).Located(TopLoc_Location()), edges_to(i).Located(TopLoc_Location()));
  for (int i = 1; i <= faces_from.Extent(); ++i) {
    const TopoDS_Shape a = faces_from(i).Located(TopLoc_Location()).Oriented(TopAbs_FORWARD);
    const TopoDS_Shape b = faces_to(i).Located(TopLoc_Location()).Oriented(TopAbs_FORWARD);
    if (!face_of.emplace(a.TShape().get(), b).second) continue;
    TopExp_Explorer ea(a, TopAbs_EDGE), eb(b, TopAbs_EDGE);
    for (; ea.More() && eb.More(); ea.Next(), eb.Next())
      if (!edge_of.IsBound(ea.Current())) edge_of.Bind(ea.Current(), eb.Current());
    if (ea.More() || eb.More()) return std::nullopt;
  }
  auto face = [&](const TopoDS_Face& f) -> std::optional<TopoDS_Face> {
    auto it = face_of.find(f.TShape().get());
    if (it == face_of.end()) return std::nullopt;
    return TopoDS::Face(it->second.Located(f.Location()).Oriented(f.Orientation()));
  };
  auto edge = [&](const TopoDS_Edge& e) -> std::optional<TopoDS_Edge> {
    const TopoDS_Shape* found = edge_of.Seek(e);
    if (!found) return std::nullopt;
    return TopoDS::Edge(found->Oriented(e.Orientation()));
  };
  brep::Model out;
  out.survey = model.survey;
  for (const brep::Primitive& p : model.primitives) {
    brep::Primitive q;
    q.kind = p.kind;
    for (const TopoDS_Face& f : p.faces) {
      auto g = face(f);
      if (!g) return std::nullopt;
      q.faces.push_back(*g);
    }
    for (const TopoDS_Edge& e : p.edges) {
      auto g = edge(e);
      if (!g) return std::nullopt;
      q.edges.push_back(*g);
    }
    for (const brep::EdgeUse& u : p.uses) {
      auto g = edge(u.edge);
      auto h = face(u.face);
      if (!g || !h) return std::nullopt;
      q.uses.push_back({*g, *h});
    }
    TopLoc_Location loc;
    if (p.kind == PrimitiveKind::surface) {
      if (q.faces.empty()) return std::nullopt;
      const Handle(Geom_Surface) s = BRep_Tool::Surface(q.faces.front(), loc);
      q.surface = Handle(Geom_BSplineSurface)::DownCast(s.IsNull() ? s : brep::unwrap(s));
      if (q.surface.IsNull()) return std::nullopt;
    } else {
      if (q.edges.empty()) return std::nullopt;
      double f = 0, l = 0;
      const Handle(Geom_Curve) c = BRep_Tool::Curve(q.edges.front(), loc, f, l);
      q.curve = Handle(Geom_BSplineCurve)::DownCast(c.IsNull() ? c : brep::unwrap(c));
      if (q.curve.IsNull()) return std::nullopt;
    }
    out.primitives.push_back(std::move(q));
  }
  return out;
}

/// Area and volume drift is accepted up to 1e-10 (issue 3), or up to twice what the adaptive
/// integrator itself wanders on the cover between two requested precisions: on some trimmed
/// B-spline faces OCCT's integrator cannot resolve 1e-10, while the pointwise deviations (by
/// evaluation, projection and along every boundary) prove the shape unchanged to 1e-12.
constexpr double noise_allowance = 2.0;

bool accepted(const MarkCheck& c) {
  auto within = [](double drift, double noise) { return drift <= 1e-10 || drift <= noise_allowance * noise; };
  return c.geometry_passed() && within(c.area_drift_rel, c.area_noise_rel) && within(c.volume_drift_rel, c.volume_noise_rel);
}

/// At most this many markings of one file (the first, and re-marks with more slots left unmarked).
constexpr int max_marking_attempts = 4;

/// What a mark with `unmarked` slots already erased still survives: those slots count as lost.
/// (Aimed erasures: each lost slot takes one from the guaranteed figures; the random figures are
/// lowered by the same count, a slight overstatement when the unmarked slots share a block.)
Robustness less_erasures(Robustness r, std::size_t unmarked) {
  auto minus = [&](std::size_t x) { return x > unmarked ? x - unmarked : 0; };
  r.erasures_survived = minus(r.erasures_survived);
  r.random_erasures_survived = minus(r.random_erasures_survived);
  r.errors_survived = std::min(r.errors_survived, r.erasures_survived / 2);  // an error costs two erasures
  r.random_errors_survived = std::min(r.random_errors_survived, r.random_erasures_survived / 2);
  return r;
}

/// Refuses a mark whose unmarked slots the code could not lose with the caller's margin: beyond
/// the guaranteed erasures always, below min_redundancy unless low redundancy is accepted.
Result<void> erasure_budget(std::size_t unmarked, std::size_t slots, const Robustness& full, const CodecParams& codec,
                            const std::vector<std::string>& reasons) {
  std::string why;
  for (const std::string& r : reasons) why += "; " + r;
  const std::string head = std::to_string(unmarked) + " of " + std::to_string(slots) +
                           " slots would be left unmarked (their faces fail the exactness check when marked" + why + ")";
  if (unmarked > full.erasures_survived)
    return fail(Errc::low_redundancy, head + ", more than the " + std::to_string(full.erasures_survived) +
                                          " the code can lose for this message; try a shorter message or another key");
  const Robustness left = less_erasures(full, unmarked);
  auto capacity = knotmark::capacity(slots, codec);
  if (!capacity) return Unexpected(capacity.error());
  const std::size_t required = capacity->erasures_required;
  if (left.random_erasures_survived < required && !codec.accept_low_redundancy)
    return fail(Errc::low_redundancy, head + ": the mark would then survive the loss of " +
                                          std::to_string(left.random_erasures_survived) + " more slots, fewer than the " +
                                          std::to_string(required) + " required (min_redundancy); pass "
                                          "--accept-low-redundancy, a shorter message or another key");
  return {};
}

Exactness exactness_of(const MarkCheck& c) {
  return {c.valid_after,
          std::max({c.max_eval_deviation_rel, c.max_projection_deviation_rel, c.max_boundary_deviation_rel}),
          c.area_drift_rel, c.volume_drift_rel, accepted(c), c.summary()};
}

/// The marked text of an attempt and OCCT's plain read of it: what a user's read of the
/// published file gives (the same parser, transfer and healing as a read of the file).
struct Probed {
  Spliced spliced;
  step::ReadModel reread;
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
/// cover's (issue 5: OCCT's healing can read a marked face into another topology than the
/// cover's, from the file's data before healing that memory no longer holds, heal_check.h).
/// The outcome is decided in that order whatever runs when: a failed check wins over anything
/// the re-read finds. OCCT exceptions propagate (the caller guards).
Result<EmbedReport> mark_once(Loaded& l, const Marking& marking, const MarkOptions& options, const fs::path& out,
                              Attempt& at) {
  // The cover of the check, which only reads it: unmarked, it is also the next attempt's shape.
  auto cover_shape = deep_copy(l.read.shape);
  if (!cover_shape) return Unexpected(cover_shape.error());
  at.spare = *cover_shape;
  auto report = brep::embed_model(marking.model, l.read.shape, marking.symbols, options.code);
  if (!report) return Unexpected(report.error());
  const bool reexport = options.mode == MarkOptions::Mode::reexport;
  // The splice needs only the report and the load's text; it is made first, so that the text can
  // be released before the check's analyzers and the re-read, the two largest allocations of an
  // embed after the cover's read. Its outcome is looked at after the check's, as before.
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
  // Without one, the re-read runs after the check, as it always did. Either way the results are
  // the same and are looked at in the same order: a failed check wins over anything the re-read
  // finds.
  //
  // Thread safety (DESIGN rule 8 forbids two STEP translations at once, not a translation beside
  // geometry work): the re-read is the process's only translation while it runs (the cover's
  // read is over; re-export, whose XDE transfer and writer share the read's document, stays
  // sequential), and it builds its own shapes from its own text. The check reads the cover copy
  // and the marked shape, which the translation never sees, and its OCCT parts (BRepCheck_Analyzer,
  // BRepGProp, BRepLib_CheckCurveOnSurface, Extrema and GeomAPI projections, BinTools writing
  // face signatures to memory) keep their state in their own objects: none of them reads or sets
  // the translator's process-wide state (occt-7.6-facts.md section 7: Interface_Static,
  // StepData_GlobalFactors, UnitsMethods, the Standard_Strtod pool, Message::DefaultMessenger).
  // Checked on the installed 7.6.3 toolkits with `nm -D --undefined-only`: TKMath, TKG2d, TKG3d,
  // TKGeomBase, TKBRep (BinTools), TKGeomAlgo and TKTopAlgo import none of them except Strtod,
  // called only by GeomTools::GetReal (text BRep reading) and TKernel's string-to-real helpers
  // (TCollection_AsciiString::RealValue, Bnd_Box/gp_Trsf::InitFromJson), which the check never
  // uses; the messenger is imported by TKShHealing and TKXSBase, which only the translator runs.
  // Handles are counted atomically. The re-read reads only the spliced bytes, which nothing
  // writes while it runs; the check writes only its result and `at.blame`, read after it ends.
  const bool probe = spliced && *spliced;
  std::optional<Result<step::ReadModel>> read;
  auto reread = [&] { read = step::read_step_text((*spliced)->bytes, out.string()); };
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

}  // namespace

Result<std::string> file_hash(const fs::path& path) {
  auto bytes = step::read_bytes(path);
  if (!bytes) return Unexpected(bytes.error());
  return hex_hash(*bytes);
}

Result<Inspection> inspect_file(const fs::path& path, const MarkOptions& given) {
  const MarkOptions options = normalised(given);
  auto loaded = load(path, options.code);
  if (!loaded) return Unexpected(loaded.error());
  const Loaded& l = *loaded;
  Inspection out;
  out.schema = l.read.info.schema;
  out.originating_system = l.read.info.originating_system;
  out.preprocessor = l.read.info.preprocessor;
  out.length_unit = l.read.info.length_unit;
  out.bytes = l.file.bytes().size();
  out.instances = l.file.instances().size();
  out.products = count_type(l.file, "PRODUCT");
  out.assembly_usages = count_type(l.file, "NEXT_ASSEMBLY_USAGE_OCCURRENCE");
  return occt::guarded("inspecting", [&]() -> Result<Inspection> {
    TopTools_IndexedMapOfShape faces, edges;
    TopExp::MapShapes(l.read.shape, TopAbs_FACE, faces);
    TopExp::MapShapes(l.read.shape, TopAbs_EDGE, edges);
    out.faces = std::size_t(faces.Extent());
    out.edges = std::size_t(edges.Extent());
    for (int i = 1; i <= faces.Extent(); ++i) ++out.faces_by_surface[surface_kind(TopoDS::Face(faces(i)))];
    out.surface_slots = l.model.survey.surface_slots;
    out.curve_slots = l.model.survey.curve_slots;
    for (const SkippedPrimitive& s : l.model.survey.skipped) ++out.skipped_by_reason[to_string(s.reason)];
    auto capacity = knotmark::capacity(l.model.survey.slots(), options.codec);
    if (!capacity) return Unexpected(capacity.error());
    out.capacity = *capacity;
    return out;
  });
}

Result<Cover> read_cover(const fs::path& path, const MarkOptions& options) {
  auto loaded = load(path, options.code);
  if (!loaded) return Unexpected(loaded.error());
  return cover_of(*loaded, path);
}

namespace {
/// A suspect from OCCT's read of a file (Suspect::read without the read).
Result<Suspect> suspect_of(step::ReadModel read);
}  // namespace

namespace {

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
  if (auto code = options.code.offset(0); !code) return Unexpected(code.error());
  const bool reexport = options.mode == MarkOptions::Mode::reexport;
  auto loaded = load(in, options.code, reexport);
  if (!loaded) return Unexpected(loaded.error());
  Loaded& l = *loaded;
  const CoverRecord& record = l.model.survey.record;
  if (record.slots.empty())
    return fail(Errc::no_capacity, in.string() + ": no B-spline surface or curve that can carry a mark");

  EmbedSummary summary;
  summary.cover = cover_of(l, in);
  summary.bytes_in = l.file.bytes().size();  // before an attempt releases the text
  summary.slots = record.slots.size();
  auto robustness = knotmark::robustness(summary.slots, payload.size(), options.codec);
  if (!robustness) return Unexpected(robustness.error());
  summary.robustness = *robustness;
  auto symbols = encode(payload, key, summary.cover.fingerprint, summary.slots, options.codec);
  if (!symbols) return Unexpected(symbols.error());

  // Wet paper: when a figure of the check fails on some faces, the primitives that changed those
  // faces are left unmarked (the decoder reads their slots as erasures) and the file is marked
  // again from a fresh read, a bounded number of times, while the code can still lose those slots.
  std::vector<bool> unmarked(l.model.primitives.size(), false);
  Marking marking;
  auto marked = Result<EmbedReport>(fail(Errc::internal, "not marked"));
  std::optional<TopoDS_Shape> spare;  // an unmarked copy of the shape, for the next attempt
  std::optional<Probed> probed;  // the text of the last attempt and its re-read, when it passed
  for (int attempt = 0;; ++attempt) {
    if (attempt > 0) {
      // The failed attempt changed the shape in place: continue on the unmarked copy taken before
      // it (the XDE document shares its geometry with the read shape: re-export reads again).
      std::optional<brep::Model> moved;
      if (spare && !reexport) {
        auto carried = occt::guarded("carrying the model over", [&]() -> Result<std::optional<brep::Model>> {
          return carried_over(l.model, l.read.shape, *spare);
        });
        if (!carried) return Unexpected(carried.error());
        moved = std::move(*carried);
      }
      if (moved) {
        l.read.shape = *spare;
        l.model = std::move(*moved);
        if (auto ok = restore_text(l, in); !ok) return Unexpected(ok.error());
      } else {
        auto again = load(in, options.code, reexport);
        if (!again) return Unexpected(again.error());
        if (again->model.survey.record.slots.size() != record.slots.size())
          return fail(Errc::internal, in.string() + ": a second read found other slots");
        l = std::move(*again);
      }
    }
    marking = marking_without(l, unmarked, *symbols);
    Attempt at;
    spare.reset();
    marked = occt::guarded("marking the shape", [&] { return mark_once(l, marking, options, out, at); });
    spare = std::move(at.spare);
    if (at.check) summary.check = exactness_of(*at.check);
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
    const std::size_t unmarked_slots = marking_without(l, unmarked, *symbols).slots_unmarked;
    if (auto ok = erasure_budget(unmarked_slots, summary.slots, summary.robustness, options.codec, summary.unmarked_reasons); !ok)
      return Unexpected(ok.error());
  }
  if (!marked) return Unexpected(marked.error());
  summary.slots_unmarked = marking.slots_unmarked;
  summary.robustness = less_erasures(summary.robustness, marking.slots_unmarked);

  Spliced written;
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
    if (auto ok = restore_text(l, in); !ok) return Unexpected(ok.error());
    auto spliced = splice(l, marking, *marked);
    if (!spliced) return Unexpected(spliced.error());
    written = std::move(*spliced);
  }
  summary.instances_rewritten = written.rewritten;
  summary.instances_appended = written.appended;
  summary.bytes_out = written.bytes.size();
  summary.output_hash = hex_hash(written.bytes);

  if (options.verify_reread || reexport) {
    // Extract from what we are about to publish, before it is published: from the probe's read
    // of these very bytes when there is one (a second read would give the same model), else
    // from a read of them.
    if (!reread) {
      auto read = step::read_step_text(written.bytes, out.string());
      if (!read) return Unexpected(read.error());
      reread = std::move(*read);
    }
    auto suspect = suspect_of(std::move(*reread));
    auto extraction = suspect ? extract(*suspect, summary.cover, key, options) : Result<Extraction>(Unexpected(suspect.error()));
    if (!extraction || !std::equal(payload.begin(), payload.end(), extraction->decoded.payload.begin(),
                                   extraction->decoded.payload.end()))
      return fail(Errc::internal, "re-reading the marked file did not give the message back" +
                                      (extraction ? std::string() : ": " + extraction.error().message));
    summary.reread_verified = true;
  }
  return Prepared{std::move(summary), std::move(written.bytes)};
}

/// Refuses, before any work, an output the write would refuse at the end.
Result<void> check_output(const fs::path& in, const fs::path& out, const step::AtomicWriteOptions& writing) {
  std::error_code ec;
  if (!writing.replace_input && fs::equivalent(in, out, ec))
    return fail(Errc::invalid_argument, out.string() + " is the input; pass --in-place to replace it");
  return step::check_output_target(out, writing);
}

}  // namespace

Result<EmbedSummary> embed_file(const fs::path& in, const fs::path& out, std::span<const std::uint8_t> payload,
                                const SecretKey& key, const MarkOptions& given) {
  const MarkOptions options = normalised(given);
  const step::AtomicWriteOptions writing = publishing(in, options);
  if (auto ok = check_output(in, out, writing); !ok) return Unexpected(ok.error());
  auto prepared = prepare_mark(in, out, payload, key, options);
  if (!prepared) return Unexpected(prepared.error());
  if (auto ok = step::write_file_atomically(out, prepared->bytes, writing); !ok) return Unexpected(ok.error());
  return std::move(prepared->summary);
}

Result<EmbedSummary> embed_file(const fs::path& in, const fs::path& out, std::span<const std::uint8_t> payload,
                                const SecretKey& key, Registry& registry, const std::string& recipient,
                                const MarkOptions& given) {
  const MarkOptions options = normalised(given);
  step::AtomicWriteOptions writing = publishing(in, options);
  for (const char* suffix : {"", "-wal", "-shm", "-journal"})
    writing.protected_files.push_back({registry.path().string() + suffix, "registry"});
  if (auto ok = check_output(in, out, writing); !ok) return Unexpected(ok.error());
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

struct Suspect::Impl {
  step::ReadModel read;
  std::vector<Fingerprint> fingerprints;
  std::vector<StructureKey> structures;
};

Suspect::Suspect(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
Suspect::Suspect(Suspect&&) noexcept = default;
Suspect& Suspect::operator=(Suspect&&) noexcept = default;
Suspect::~Suspect() = default;
const std::vector<Fingerprint>& Suspect::fingerprints() const noexcept { return impl_->fingerprints; }
const std::vector<std::int64_t>& Suspect::structure_keys() const noexcept { return impl_->structures; }

const TopoDS_Shape& SuspectAccess::shape(const Suspect& s) { return s.impl_->read.shape; }
const step::ReadModel& SuspectAccess::read(const Suspect& s) { return s.impl_->read; }

// One read of the file, OCCT's. (A hash of the bytes, which nothing used, read it a second time:
// 1-2 % of `extract --registry`.)
Result<Suspect> Suspect::read(const fs::path& path, SuspectUse use) {
  auto read = step::read_step(path, false, use == SuspectUse::verify ? step::ReadDetail::full : step::ReadDetail::shape);
  if (!read) return Unexpected(read.error());
  return SuspectAccess::make(std::move(*read));
}

Result<Suspect> SuspectAccess::make(step::ReadModel read) {
  return occt::guarded("reading the suspect", [&]() -> Result<Suspect> {
    auto impl = std::make_unique<Suspect::Impl>();
    impl->read = std::move(read);
    const brep::StegoNets nets = brep::all_nets(impl->read.shape);
    const double size = brep::model_size(impl->read.shape);
    for (const auto& s : nets.surfaces) impl->fingerprints.push_back(brep::print_surface(*s, size).fingerprint);
    for (const auto& c : nets.curves) impl->fingerprints.push_back(brep::print_curve(*c, size).fingerprint);
    for (const auto& s : nets.surfaces) {
      const brep::RepeatedRows r = brep::repeated_rows(*s);
      impl->structures.push_back(structure_key(PrimitiveKind::surface, s->UDegree(), std::size_t(s->NbUPoles() - int(r.u)),
                                               s->VDegree(), std::size_t(s->NbVPoles() - int(r.v))));
    }
    for (const auto& c : nets.curves)
      impl->structures.push_back(structure_key(PrimitiveKind::curve, c->Degree(), std::size_t(c->NbPoles())));
    return Suspect(std::move(impl));
  });
}

namespace {
Result<Suspect> suspect_of(step::ReadModel read) { return SuspectAccess::make(std::move(read)); }
}  // namespace

namespace {

Result<std::vector<SlotEvidence>> read_slots_under(const Suspect& suspect, const Cover& cover, const MarkOptions& options,
                                                   std::size_t choice, std::size_t& choices) {
  auto readings = extract(cover.record, SuspectAccess::shape(suspect), options.code, choice, choices);
  if (!readings) return Unexpected(readings.error());
  std::vector<SlotEvidence> out;
  out.reserve(readings->size());
  for (const SlotReading& r : *readings)
    out.push_back({r.symbol, r.erasure == Erasure::none ? "" : to_string(r.erasure), r.offset_rel, r.residual});
  return out;
}

}  // namespace

Result<std::vector<SlotEvidence>> read_slots(const Suspect& suspect, const Cover& cover, const MarkOptions& given) {
  std::size_t choices = 1;
  return read_slots_under(suspect, cover, normalised(given), 0, choices);
}

Result<Extraction> extract(const Suspect& suspect, const Cover& cover, const SecretKey& key, const MarkOptions& given) {
  const MarkOptions options = normalised(given);
  std::size_t choices = 1;
  Result<Extraction> first = fail(Errc::no_valid_mark, "no reading");
  // A moved symmetric part pairs its nets in several equally good ways; the MAC picks the right one.
  for (std::size_t choice = 0; choice < std::min(choices, max_registration_choices); ++choice) {
    auto evidence = read_slots_under(suspect, cover, options, choice, choices);
    if (!evidence) return Unexpected(evidence.error());
    std::vector<std::optional<std::uint32_t>> symbols;
    for (const SlotEvidence& e : *evidence) symbols.push_back(e.symbol);
    auto decoded = decode(symbols, key, cover.fingerprint, options.codec);
    if (decoded) return Extraction{std::move(*decoded), std::move(*evidence)};
    if (decoded.error().code != Errc::no_valid_mark) return Unexpected(decoded.error());
    if (choice == 0) first = Unexpected(decoded.error());
  }
  return first;
}

}  // namespace knotmark
