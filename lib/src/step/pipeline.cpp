// The file-level API (knotmark.h): one read of a STEP file gives its text (for the splice) and its
// shape (for the in-memory mark and its checks); both are marked with the same maps.
#include <BRep_Tool.hxx>
#include <Geom_BSplineCurve.hxx>
#include <Geom_BSplineSurface.hxx>
#include <NCollection_DataMap.hxx>
#include <Standard_Failure.hxx>
#include <TopTools_ShapeMapHasher.hxx>
#include <GeomAbs_SurfaceType.hxx>
#include <BRepAdaptor_Surface.hxx>
#include <TopExp.hxx>
#include <TopExp_Explorer.hxx>
#include <TopTools_IndexedMapOfShape.hxx>
#include <TopoDS.hxx>
#include <gp_Mat.hxx>
#include <gp_Quaternion.hxx>

#include <sodium.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <functional>
#include <future>
#include <map>
#include <numbers>
#include <numeric>
#include <optional>
#include <set>
#include <unistd.h>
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

namespace knotmark {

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

MarkOptions normalised(MarkOptions options) {
  options.codec.symbol_bits = options.code.bits;  // one knob for the bits per slot
  return options;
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

Result<EmbedSummary> embed_file(const fs::path& in, const fs::path& out, std::span<const std::uint8_t> payload,
                                const SecretKey& key, const MarkOptions& given) {
  const MarkOptions options = normalised(given);
  std::error_code ec;
  if (!options.replace_in_place && fs::equivalent(in, out, ec))
    return fail(Errc::invalid_argument, out.string() + " is the input; pass --in-place to replace it");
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
    auto bytes = step::write_document(l.read, out.parent_path() / (".knotmark-xde-" + std::to_string(::getpid()) + ".step"));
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
  if (auto ok = step::write_file_atomically(out, written.bytes, {in, options.replace_in_place}); !ok)
    return Unexpected(ok.error());
  return summary;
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

struct SuspectAccess {
  static Result<Suspect> make(step::ReadModel read);
  static const TopoDS_Shape& shape(const Suspect& s) { return s.impl_->read.shape; }
  static const step::ReadModel& read(const Suspect& s) { return s.impl_->read; }
};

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

/// At most this many equally good registrations of a moved symmetric suspect are tried (each is
/// one more MAC check: the chance of a false mark stays ~8·2^-64).
constexpr std::size_t max_registration_choices = 8;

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

const char* to_string(FaceVerdict verdict) noexcept {
  switch (verdict) {
    case FaceVerdict::identical: return "identical";
    case FaceVerdict::reparameterized: return "reparameterized";
    case FaceVerdict::modified: return "modified";
    case FaceVerdict::missing: return "missing";
    case FaceVerdict::added: return "added";
  }
  return "modified";
}

namespace {

/// A primitive is as good as its worst slot.
enum class PrimitiveVerdict { identical, reparameterized, modified, missing };

// The verdict of a face pair whose prints say "same point set, same boundary": the slots of its
// surface decide identical or reparameterized when it has any, else its parameters' hash; then
// the number of assembly instances must agree.
void judge_same_face(const FacePrint& cover, const FacePrint& suspect, const std::vector<PrimitiveVerdict>& primitives,
                     FaceComparison& out) {
  if (cover.primitive && *cover.primitive < primitives.size()) {
    switch (primitives[*cover.primitive]) {
      case PrimitiveVerdict::identical: out.verdict = FaceVerdict::identical; break;
      case PrimitiveVerdict::reparameterized: out.verdict = FaceVerdict::reparameterized; out.why = "Möbius reparameterization"; break;
      case PrimitiveVerdict::modified:
        out.verdict = FaceVerdict::modified;
        out.why = "knots or weights that no Möbius map explains";
        break;
      case PrimitiveVerdict::missing:
        out.verdict = FaceVerdict::modified;
        out.why = "its control net is not in the suspect";
        break;
    }
  } else if (brep::same_parameters(cover, suspect)) {
    out.verdict = FaceVerdict::identical;
  } else if (cover.kind == SurfaceKind::bspline || cover.kind == SurfaceKind::bezier) {
    // No slot, so no recorded knots to fit a map to; the mark never touches such a surface.
    out.verdict = FaceVerdict::modified;
    out.why = "other knots or weights on a surface without slots";
  } else {
    out.verdict = FaceVerdict::reparameterized;
    out.why = "other placement of the same surface";
  }
  if (cover.instances != suspect.instances) {
    out.verdict = FaceVerdict::modified;
    out.why = "assembly instances " + std::to_string(cover.instances) + " -> " + std::to_string(suspect.instances);
  }
}

/// How far a registration may move the cover's anchors and still be no motion: the net matching's
/// tolerance (match.cpp's match_tolerance_rel).
constexpr double no_motion_rel = 1e-5;

bool moves_the_model(const CoverRecord& record, const brep::Similarity& t) {
  const double size = record.model_size > 0 ? record.model_size : 1.0;
  for (const PrimitiveRecord& p : record.primitives) {
    const brep::Point3 moved = t.apply(p.anchor);
    if (std::hypot(moved[0] - p.anchor[0], moved[1] - p.anchor[1], moved[2] - p.anchor[2]) > no_motion_rel * size)
      return true;
  }
  return false;
}

Registration registration_of(const brep::Similarity& t) {
  const auto& r = t.rotation;
  gp_Mat m(r[0][0], r[0][1], r[0][2], r[1][0], r[1][1], r[1][2], r[2][0], r[2][1], r[2][2]);
  gp_Vec axis;
  double angle = 0;
  gp_Quaternion(m).GetVectorAndAngle(axis, angle);
  Registration out;
  out.scale = t.scale;
  out.angle_deg = angle * 180.0 / std::numbers::pi;
  if (axis.Magnitude() > 0) out.axis = {axis.X() / axis.Magnitude(), axis.Y() / axis.Magnitude(), axis.Z() / axis.Magnitude()};
  out.translation = t.shift;
  return out;
}

/// The orientation (symmetry bits, as brep::match gives them) under which net `i` of `nets` has the
/// structure of `r` and sample poles within `tol` of its record, seen through `to_cover`.
std::optional<std::uint8_t> samples_agree(const PrimitiveRecord& r, const brep::StegoNets& nets, std::size_t i,
                                          const brep::Similarity& to_cover, double tol) {
  if (!brep::same_structure(r, nets, i)) return std::nullopt;
  const bool surface = i < nets.surfaces.size();
  for (unsigned bits = 0; bits < (surface ? 8u : 4u); bits += surface ? 1u : 2u) {
    const std::vector<std::array<double, 3>> samples =
        surface ? brep::samples_under(*nets.surfaces[i], bits) : brep::samples_under(*nets.curves[i - nets.surfaces.size()], bits);
    if (samples.size() != r.sample_poles.size()) continue;
    bool all_near = true;
    for (std::size_t k = 0; k < samples.size() && all_near; ++k) {
      const brep::Point3 p = to_cover.apply(samples[k]);
      const auto& q = r.sample_poles[k];
      all_near = std::hypot(p[0] - q[0], p[1] - q[1], p[2] - q[2]) <= tol;
    }
    if (all_near) return std::uint8_t(bits);
  }
  return std::nullopt;
}

/// Unmarked nets that the matcher left out because two suspect nets fit them equally well (it
/// will not guess a slot's net), or because the suspect holds them in another form (called again
/// with alternative_forms): for verify either is the same geometry, so each takes the first
/// unpaired suspect net of its structure whose sample poles agree within the matcher's tolerance
/// (match.cpp's match_tolerance_rel), seen through the registration if there is one.
void pair_ambiguous_nets(const CoverRecord& all, std::size_t first, const brep::StegoNets& nets,
                         const std::optional<brep::Similarity>& registration,
                         std::vector<std::optional<brep::Match>>& matches, std::vector<bool>& paired) {
  const double size = all.model_size > 0 ? all.model_size : 1.0;
  const brep::Similarity to_cover = registration ? registration->inverse() : brep::Similarity{};
  for (std::size_t k = first; k < all.primitives.size(); ++k) {
    if (matches[k]) continue;
    for (std::size_t i = 0; i < paired.size(); ++i)
      if (!paired[i] && samples_agree(all.primitives[k], nets, i, to_cover, no_motion_rel * size)) {
        paired[i] = true;
        matches[k] = brep::Match{i, {}, false};
        break;
      }
  }
}

/// Slotted primitives that the matcher left out as a tie between twin nets (two suspect nets
/// equal within the tolerance, e.g. occt__trj6_k1-td-214 rounded: nets 1e-8 of the size apart),
/// which extraction rightly erases: verify reads every slot of such a primitive on each unpaired
/// net whose samples agree, and the first net on which all of them fit a Möbius map explains it
/// (reparameterized; its offsets are read but not decoded). A net on which some slot fits no map
/// explains nothing, so a modified twin stays missing.
void pair_twin_primitives(const CoverRecord& record, const brep::StegoNets& nets, const OffsetCode& code,
                          const std::optional<brep::Similarity>& registration,
                          std::vector<std::optional<brep::Match>>& matches, std::vector<bool>& paired,
                          std::vector<PrimitiveVerdict>& verdicts) {
  const double size = record.model_size > 0 ? record.model_size : 1.0;
  const brep::Similarity to_cover = registration ? registration->inverse() : brep::Similarity{};
  for (std::size_t k = 0; k < record.primitives.size() && k < verdicts.size(); ++k) {
    if (matches[k] || verdicts[k] != PrimitiveVerdict::missing) continue;
    for (std::size_t i = 0; i < paired.size(); ++i) {
      if (paired[i]) continue;
      const auto bits = samples_agree(record.primitives[k], nets, i, to_cover, no_motion_rel * size);
      if (!bits) continue;
      bool all_read = true;
      for (const SlotRecord& slot : record.slots)
        if (slot.primitive == k && all_read)
          all_read = bool(brep::read_direction(record.primitives[k], slot_direction(slot), nets, i, *bits, code));
      if (!all_read) continue;
      paired[i] = true;
      matches[k] = brep::Match{i, {*bits}, false};
      verdicts[k] = PrimitiveVerdict::reparameterized;
      break;
    }
  }
}

/// The unpaired nets of `nets` in the other form that the STEP reader could have given them:
/// with `periodic`, an open net that closes within `closure` made periodic (brep::closed_form for
/// surfaces; a curve whose end poles meet, as StepToGeom does for a closed curve), else a periodic
/// net made open (SetNotPeriodic). Nullopt when no net has such a form. Throws Standard_Failure.
std::optional<brep::StegoNets> alternative_forms(const brep::StegoNets& nets, const std::vector<bool>& paired,
                                                 bool periodic, double closure) {
  brep::StegoNets out = nets;
  bool any = false;
  for (std::size_t i = 0; i < nets.surfaces.size(); ++i) {
    const Geom_BSplineSurface& s = *nets.surfaces[i];
    if (paired[i]) continue;
    Handle(Geom_BSplineSurface) other;
    if (periodic) {
      other = brep::closed_form(s, closure);
    } else if (s.IsUPeriodic() || s.IsVPeriodic()) {
      other = Handle(Geom_BSplineSurface)::DownCast(s.Copy());
      if (s.IsUPeriodic()) other->SetUNotPeriodic();
      if (s.IsVPeriodic()) other->SetVNotPeriodic();
    }
    if (other.IsNull()) continue;
    out.surfaces[i] = other;
    any = true;
  }
  for (std::size_t i = 0; i < nets.curves.size(); ++i) {
    const Geom_BSplineCurve& c = *nets.curves[i];
    if (paired[nets.surfaces.size() + i] || c.IsPeriodic() != !periodic) continue;
    if (periodic && (c.Degree() < 2 || c.Pole(1).Distance(c.Pole(c.NbPoles())) > closure)) continue;
    const Handle(Geom_BSplineCurve) other = Handle(Geom_BSplineCurve)::DownCast(c.Copy());
    try {
      if (periodic) other->SetPeriodic();
      else other->SetNotPeriodic();
    } catch (const Standard_Failure&) {
      continue;  // knots that admit no periodic form: the net has no other form
    }
    out.curves[i] = other;
    any = true;
  }
  return any ? std::optional<brep::StegoNets>(std::move(out)) : std::nullopt;
}

using Placement = std::array<double, 12>;

/// How far two placements' entries may differ and be the same location: rotation entries of 1,
/// translations as a fraction of the model size (a location re-read from 17-digit reals is
/// exact to ~1e-15; the matcher's own tolerance is 1e-5).
constexpr double same_place_rel = 1e-7;

bool same_place(const Placement& a, const Placement& b, double size) {
  for (std::size_t k = 0; k < a.size(); ++k)
    if (std::abs(a[k] - b[k]) > (k % 4 == 3 ? same_place_rel * size : same_place_rel)) return false;
  return true;
}

/// `t` as a row-major 3×4 matrix (scale · rotation | shift), the inverse of brep::similarity_of.
Placement placement_of(const brep::Similarity& t) {
  Placement m{};
  for (std::size_t r = 0; r < 3; ++r) {
    for (std::size_t c = 0; c < 3; ++c) m[4 * r + c] = t.scale * t.rotation[r][c];
    m[4 * r + 3] = t.shift[r];
  }
  return m;
}

/// Where the suspect's assembly instances lie in the cover. A suspect net or face placed at L' in
/// the suspect's model is L_i · g in the cover's model (T the registration, cover → suspect), so
/// its own geometry g' is seen in the cover's frame of its part as L_i⁻¹ · T⁻¹ · L' · g'. L_i, the
/// cover instance it is, is learned from the instances that brep::match paired in the model's
/// frame; a placement with none learned (a part without a paired net) is taken to be where a
/// moved copy keeps it: L_i = L' (BRepBuilderAPI_Transform and the STEP writer keep an instance's
/// location and move its geometry by L⁻¹·T·L), unless the learned ones say that the suspect's
/// part geometry is the cover's (the motion went into the locations, L' = T · L_i).
struct InstanceFrames {
  brep::Similarity to_cover;  ///< T⁻¹ (identity without registration)
  std::vector<std::pair<Placement, Placement>> cover_of;  ///< suspect placement -> cover location
  bool geometry_moved = true;  ///< for placements with none learned: L_i = L' (else L' = T · L_i)

  brep::Similarity to_part(const Placement& at) const {
    const brep::Similarity model = brep::compose(to_cover, brep::similarity_of(at));  // T⁻¹ · L'
    for (const auto& [suspect, cover] : cover_of)
      if (suspect == at) return brep::compose(brep::similarity_of(cover).inverse(), model);
    return geometry_moved ? brep::compose(brep::similarity_of(at).inverse(), model) : brep::Similarity{};
  }
};

/// The frames of an assembly suspect from the instances paired by brep::match. A suspect
/// placement that holds two different cover locations (an assembly flattened into one frame, as
/// IGES does) is left to the default.
InstanceFrames frames_of(const CoverRecord& record, const brep::StegoNets& nets,
                         const std::vector<brep::InstancePair>& pairs, const std::optional<brep::Similarity>& registration) {
  InstanceFrames f;
  if (registration) f.to_cover = registration->inverse();
  const double size = record.model_size > 0 ? record.model_size : 1.0;
  std::vector<Placement> conflicting;
  std::size_t kept = 0, moved_location = 0;  // pairs with L' = L_i, and with T⁻¹ · L' = L_i
  for (const brep::InstancePair& p : pairs) {
    if (p.primitive >= record.primitives.size() || p.instance >= record.primitives[p.primitive].instances.size()) continue;
    if (p.stego_index >= nets.placements.size() || p.placement >= nets.placements[p.stego_index].size()) continue;
    const Placement& at = nets.placements[p.stego_index][p.placement];
    const Placement& cover = record.primitives[p.primitive].instances[p.instance];
    kept += same_place(at, cover, size);
    moved_location += same_place(placement_of(brep::compose(f.to_cover, brep::similarity_of(at))), cover, size);
    if (std::find(conflicting.begin(), conflicting.end(), at) != conflicting.end()) continue;
    auto known = std::find_if(f.cover_of.begin(), f.cover_of.end(), [&](const auto& e) { return e.first == at; });
    if (known == f.cover_of.end()) {
      f.cover_of.emplace_back(at, cover);
    } else if (!same_place(known->second, cover, size)) {
      conflicting.push_back(at);
      f.cover_of.erase(known);
    }
  }
  f.geometry_moved = kept >= moved_location;
  return f;
}

/// Whether every slot of record primitive `k` fits a Möbius map on net `i` in one of `orientations`.
bool slots_read(const CoverRecord& record, std::size_t k, const brep::StegoNets& nets, std::size_t i,
                const std::vector<std::uint8_t>& orientations, const OffsetCode& code) {
  for (const SlotRecord& slot : record.slots) {
    if (slot.primitive != k) continue;
    const bool fits = std::any_of(orientations.begin(), orientations.end(), [&](std::uint8_t o) {
      return bool(brep::read_direction(record.primitives[k], slot_direction(slot), nets, i, o, code));
    });
    if (!fits) return false;
  }
  return true;
}

/// The instances of an assembly's slotted primitives other than the one its slots were read on
/// (brep::match reads the first found): each must carry the mark too, or the primitive is
/// modified (one instance's knots or weights changed).
/// Also, a primitive whose slots extraction's matcher left missing, but which verify's matcher
/// (the record's unmarked nets taken along, so other ties and registrations) paired, is present
/// when every slot fits a Möbius map on that net (occt__trj3_s1-id-203 moved: 2 primitives).
void judge_other_instances(const CoverRecord& record, const brep::StegoNets& nets, const OffsetCode& code,
                           const std::vector<brep::InstancePair>& instances,
                           const std::vector<std::optional<brep::Match>>& matches, std::vector<PrimitiveVerdict>& verdicts) {
  for (std::size_t k = 0; k < verdicts.size(); ++k)
    if (verdicts[k] == PrimitiveVerdict::missing && matches[k])
      verdicts[k] = slots_read(record, k, nets, matches[k]->stego_index, matches[k]->stego_orientations, code)
                        ? PrimitiveVerdict::reparameterized
                        : PrimitiveVerdict::modified;
  for (const brep::InstancePair& p : instances) {
    if (p.primitive >= verdicts.size() || !matches[p.primitive] || matches[p.primitive]->stego_index == p.stego_index) continue;
    if (!slots_read(record, p.primitive, nets, p.stego_index, p.orientations, code))
      verdicts[p.primitive] = std::max(verdicts[p.primitive], PrimitiveVerdict::modified);
  }
}

/// Unpaired suspect nets of an assembly seen in their part's frame (InstanceFrames): a net whose
/// sample poles agree with a primitive or unmarked net of `all` (within the matcher's tolerance)
/// is another instance of it, not an added net, and an unmarked net so found is not missing. A
/// slotted primitive takes the net only if every one of its slots fits a Möbius map there; one
/// that the matcher left without a net (a tie) is then reparameterized. A net that agrees with a
/// slotted primitive on which some slot fits no map, and with nothing else, is that primitive's
/// instance, modified. `verdicts` covers the slotted primitives, the first of `all`.
void pair_placed_nets(const CoverRecord& all, const CoverRecord& record, const brep::StegoNets& nets,
                      const InstanceFrames& frames, const OffsetCode& code,
                      std::vector<std::optional<brep::Match>>& matches, std::vector<bool>& paired,
                      std::vector<PrimitiveVerdict>& verdicts) {
  const double tol = no_motion_rel * (all.model_size > 0 ? all.model_size : 1.0);
  constexpr Placement identity{1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0};
  for (std::size_t i = 0; i < paired.size(); ++i) {
    if (paired[i]) continue;
    const bool listed = i < nets.placements.size() && !nets.placements[i].empty();
    std::optional<std::size_t> unreadable;  // a slotted primitive whose samples agree, no slot map
    for (const Placement& at : listed ? nets.placements[i] : std::vector<Placement>{identity}) {
      const brep::Similarity to_part = frames.to_part(at);
      // Primitives still without a net first: twin primitives (equal sample poles, a tie for the
      // matcher) each get one of their twin nets rather than all going to the first twin.
      std::vector<std::size_t> order(all.primitives.size());
      std::iota(order.begin(), order.end(), std::size_t{0});
      std::stable_partition(order.begin(), order.end(), [&](std::size_t k) {
        return k < verdicts.size() ? verdicts[k] == PrimitiveVerdict::missing : !matches[k];
      });
      for (std::size_t k : order) {
        if (paired[i]) break;
        const auto bits = samples_agree(all.primitives[k], nets, i, to_part, tol);
        if (!bits) continue;
        if (k < verdicts.size()) {
          if (!slots_read(record, k, nets, i, {*bits}, code)) {
            unreadable = k;
            continue;
          }
          if (verdicts[k] == PrimitiveVerdict::missing) verdicts[k] = PrimitiveVerdict::reparameterized;
        }
        paired[i] = true;
        if (!matches[k]) matches[k] = brep::Match{i, {*bits}, false};
      }
      if (paired[i]) break;
    }
    if (!paired[i] && unreadable) {
      paired[i] = true;
      verdicts[*unreadable] = PrimitiveVerdict::modified;
      if (!matches[*unreadable]) matches[*unreadable] = brep::Match{i, {}, false};
    }
  }
}

// `to_cover`: the registration of a moved suspect, undone before printing its faces. With
// `frames` (an assembly), every instance is compared on its own: a cover face placed N times is
// N faces, and each suspect face is printed in its part's frame (InstanceFrames).
void compare_faces(const Suspect& suspect, const Cover& cover, const std::vector<PrimitiveVerdict>& primitives,
                   const std::optional<brep::Similarity>& to_cover, const InstanceFrames* frames,
                   GeometryComparison& out) {
  const std::vector<FacePrint>& recorded = *cover.record.faces;
  std::vector<FacePrint> cover_faces;
  std::vector<std::size_t> recorded_index;  // cover_faces -> recorded
  if (frames) {
    for (std::size_t k = 0; k < recorded.size(); ++k)
      for (std::uint32_t n = 0; n < std::max(recorded[k].instances, 1u); ++n) {
        cover_faces.push_back(recorded[k]);
        cover_faces.back().instances = 1;
        recorded_index.push_back(k);
      }
  } else {
    cover_faces = recorded;
    for (std::size_t k = 0; k < recorded.size(); ++k) recorded_index.push_back(k);
  }
  const step::ReadModel& read = SuspectAccess::read(suspect);
  std::vector<FacePrint> suspect_faces;
  std::vector<brep::PrintedFace> printed =
      frames ? brep::print_face_instances(read.shape, cover.record.model_size,
                                          [&](const brep::FacePlacement& at) -> std::optional<brep::Similarity> {
                                            return frames->to_part(at);
                                          })
             : brep::print_faces(read.shape, cover.record.model_size, to_cover);
  for (brep::PrintedFace& f : printed) {
    if (const int* id = read.face_surface_id.Seek(step::topology_key(f.face))) f.print.entity = std::uint64_t(*id);
    suspect_faces.push_back(std::move(f.print));
  }
  out.faces_compared = true;
  for (const brep::FacePair& pair : brep::match_faces(cover_faces, suspect_faces)) {
    FaceComparison c;
    if (pair.cover) c.cover_face = recorded_index[*pair.cover];
    c.suspect_face = pair.suspect;
    const FacePrint* a = pair.cover ? &cover_faces[*pair.cover] : nullptr;
    const FacePrint* b = pair.suspect ? &suspect_faces[*pair.suspect] : nullptr;
    c.kind = a ? a->kind : b->kind;
    c.cover_entity = a ? a->entity : 0;
    c.suspect_entity = b ? b->entity : 0;
    if (!b) {
      c.verdict = FaceVerdict::missing;
      c.why = "no face of the suspect there";
    } else if (!a) {
      c.verdict = FaceVerdict::added;
      c.why = pair.why;
    } else if (!pair.same) {
      c.verdict = FaceVerdict::modified;
      c.why = pair.why;
    } else {
      judge_same_face(*a, *b, primitives, c);
    }
    FaceCounts& n = out.faces;
    switch (c.verdict) {
      case FaceVerdict::identical: ++n.identical; break;
      case FaceVerdict::reparameterized: ++n.reparameterized; break;
      case FaceVerdict::modified: ++n.modified; break;
      case FaceVerdict::missing: ++n.missing; break;
      case FaceVerdict::added: ++n.added; break;
    }
    out.face_list.push_back(std::move(c));
  }
}

// The suspect's B-spline nets, printed at the cover's scale, against every net the cover had
// (those with slots and those without): one of the cover's unmarked nets that the suspect lacks
// is missing, a suspect net in neither is added. A net that the matcher paired with a slotted
// primitive (also through its tolerant and registered passes) is never added. With a record of
// format 3, the unmarked nets go through the same matcher as the slotted ones (rounded and moved
// suspects pair them too); older records hold only their fingerprints, compared exactly.
// `choice` selects among equally good registrations (brep::match), `*choices` receives their number.
void compare_unmarked_nets(const CoverRecord& record, const brep::StegoNets& nets, const OffsetCode& code,
                           std::size_t choice, std::size_t* choices, std::vector<PrimitiveVerdict>& verdicts,
                           GeometryComparison& out, std::optional<brep::Similarity>& registration,
                           std::optional<InstanceFrames>& frames) {
  const bool detailed = std::all_of(record.unmarked_nets.begin(), record.unmarked_nets.end(),
                                    [](const NetRecord& n) { return !n.sample_poles.empty(); });
  CoverRecord all = record;
  if (detailed)
    for (const NetRecord& n : record.unmarked_nets) {
      PrimitiveRecord p;
      p.fingerprint = n.fingerprint;
      p.kind = n.kind;
      // Only degree and pole count matter to the matcher: {0, 1} with end multiplicities that sum to them.
      auto direction = [](std::uint32_t degree, std::uint32_t poles) {
        return KnotVector{int(degree), {0.0, 1.0}, {int(degree) + 1, int(poles)}};
      };
      p.u = direction(n.structure[0], n.structure[1]);
      if (n.kind == PrimitiveKind::surface) p.v = direction(n.structure[2], n.structure[3]);
      p.sample_poles = n.sample_poles;
      p.anchor = n.anchor;
      all.primitives.push_back(std::move(p));
    }
  std::vector<brep::InstancePair> instances;
  std::vector<std::optional<brep::Match>> matches = brep::match(all, nets, choice, choices, &registration, &instances);
  std::vector<bool> paired(nets.surfaces.size() + nets.curves.size(), false);
  for (const auto& m : matches)
    if (m) paired[m->stego_index] = true;
  for (const brep::InstancePair& p : instances) paired[p.stego_index] = true;  // a primitive's other instances
  pair_twin_primitives(record, nets, code, registration, matches, paired, verdicts);
  if (detailed) {
    pair_ambiguous_nets(all, record.primitives.size(), nets, registration, matches, paired);
    // The reader makes a net periodic when it closes within Precision::Confusion(), and a copy
    // whose reals were rounded or rescaled closes a little more or less: its other form is
    // compared too (alternative_forms).
    const double closure = no_motion_rel * (record.model_size > 0 ? record.model_size : 1.0) *
                           (registration ? registration->scale : 1.0);
    for (bool periodic : {true, false})
      if (auto other = alternative_forms(nets, paired, periodic, closure))
        pair_ambiguous_nets(all, record.primitives.size(), *other, registration, matches, paired);
  }
  frames.reset();
  if (std::any_of(record.primitives.begin(), record.primitives.end(), [](const PrimitiveRecord& p) { return !p.instances.empty(); })) {
    frames = frames_of(record, nets, instances, registration);
    judge_other_instances(record, nets, code, instances, matches, verdicts);
    pair_placed_nets(detailed ? all : record, record, nets, *frames, code, matches, paired, verdicts);
  }
  std::multiset<Fingerprint> suspect_nets;
  const double size = record.model_size;
  for (std::size_t i = 0; i < nets.surfaces.size(); ++i)
    if (!paired[i]) suspect_nets.insert(brep::print_surface(*nets.surfaces[i], size).fingerprint);
  for (std::size_t i = 0; i < nets.curves.size(); ++i)
    if (!paired[nets.surfaces.size() + i]) suspect_nets.insert(brep::print_curve(*nets.curves[i], size).fingerprint);
  // A further copy of a slotted net is no news: the record keeps a slotted net's fingerprint
  // once, and leaves its duplicates out of unmarked_nets. Nor is a further copy of a suspect net
  // that was paired: a moved copy can hold one curve per edge where the cover shared one among
  // several edges (occt__bug24595_281390 moved and rescaled: 42 curves for the cover's 39).
  std::multiset<Fingerprint> cover_nets;
  for (const PrimitiveRecord& p : record.primitives) cover_nets.insert(p.fingerprint);
  for (std::size_t i = 0; i < paired.size() && !suspect_nets.empty(); ++i)
    if (paired[i])
      cover_nets.insert(i < nets.surfaces.size() ? brep::print_surface(*nets.surfaces[i], size).fingerprint
                                                 : brep::print_curve(*nets.curves[i - nets.surfaces.size()], size).fingerprint);
  if (detailed) {
    for (std::size_t k = record.primitives.size(); k < matches.size(); ++k) out.missing += !matches[k];
  } else {
    for (const NetRecord& n : record.unmarked_nets) {
      out.missing += !suspect_nets.count(n.fingerprint);
      cover_nets.insert(n.fingerprint);
    }
  }
  for (const Fingerprint& f : suspect_nets) out.added += !cover_nets.count(f);
}

}  // namespace

Result<GeometryComparison> compare_geometry(const Suspect& suspect, const Cover& cover, const MarkOptions& options) {
  auto evidence = read_slots(suspect, cover, options);
  if (!evidence) return Unexpected(evidence.error());
  using Verdict = PrimitiveVerdict;
  std::vector<Verdict> verdict(cover.record.primitives.size(), Verdict::identical);
  for (std::size_t k = 0; k < evidence->size(); ++k) {
    const SlotEvidence& e = (*evidence)[k];
    Verdict v = e.symbol || e.erasure == "offset out of range" ? Verdict::reparameterized
                : e.erasure == "unchanged"                    ? Verdict::identical
                : e.erasure == "missing"                      ? Verdict::missing
                                                              : Verdict::modified;
    Verdict& p = verdict[cover.record.slots[k].primitive];
    p = std::max(p, v);
  }
  auto count = [](const std::vector<Verdict>& verdicts, GeometryComparison& g) {
    for (Verdict v : verdicts) {
      g.identical += v == Verdict::identical;
      g.reparameterized += v == Verdict::reparameterized;
      g.modified += v == Verdict::modified;
      g.missing += v == Verdict::missing;
    }
  };
  const OffsetCode code = normalised(options).code;
  // A symmetric part moved as a whole has several equally good registrations (brep::match); the
  // one that leaves the fewest nets and faces unexplained is the comparison.
  auto problems = [](const GeometryComparison& g) {
    return g.missing + g.added + g.faces.modified + g.faces.missing + g.faces.added;
  };
  auto nets = occt::guarded("listing the suspect's nets", [&]() -> Result<brep::StegoNets> {
    return brep::all_nets(SuspectAccess::shape(suspect));
  });
  if (!nets) return Unexpected(nets.error());
  std::optional<GeometryComparison> best;
  std::size_t choices = 1;
  for (std::size_t choice = 0; choice < std::min(choices, max_registration_choices); ++choice) {
    GeometryComparison out;
    std::vector<Verdict> twin_verdicts = verdict;  // twins paired by their slots (pair_twin_primitives)
    std::optional<brep::Similarity> registration;
    std::optional<InstanceFrames> frames;  // an assembly: faces compared per instance
    auto nets_ok = occt::guarded("comparing nets", [&]() -> Result<void> {
      compare_unmarked_nets(cover.record, *nets, code, choice, &choices, twin_verdicts, out, registration, frames);
      return {};
    });
    if (!nets_ok) return Unexpected(nets_ok.error());
    count(twin_verdicts, out);
    // A registration that moves no anchor beyond the face tolerance is no motion (a damaged
    // suspect can need one to pair its nets): faces are then compared as they are.
    if (registration && moves_the_model(cover.record, *registration)) out.registration = registration_of(*registration);
    else registration.reset();
    if (cover.record.faces) {
      auto faces = occt::guarded("comparing faces", [&]() -> Result<void> {
        compare_faces(suspect, cover, twin_verdicts,
                      registration ? std::optional<brep::Similarity>(registration->inverse()) : std::nullopt,
                      frames ? &*frames : nullptr, out);
        return {};
      });
      if (!faces) return Unexpected(faces.error());
    }
    if (!best || problems(out) < problems(*best)) best = std::move(out);
    if (problems(*best) == 0) break;
  }
  return *best;
}

}  // namespace knotmark
