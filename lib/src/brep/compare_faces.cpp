// Verify's face comparison (compare_faces.h): face prints paired by brep::match_faces, and the
// verdict of each pair.
#include "brep/compare_faces.h"

#include <algorithm>
#include <string>

#include "brep/face_print.h"

namespace knotmark {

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

}  // namespace knotmark

namespace knotmark::brep {

namespace {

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

}  // namespace

// `to_cover`: the registration of a moved suspect, undone before printing its faces. With
// `frames` (an assembly), every instance is compared on its own: a cover face placed N times is
// N faces, and each suspect face is printed in its part's frame (InstanceFrames).
void compare_faces(const TopoDS_Shape& suspect, const FaceEntity& entity_of, const CoverRecord& record,
                   const std::vector<PrimitiveVerdict>& primitives, const std::optional<brep::Similarity>& to_cover,
                   const InstanceFrames* frames, GeometryComparison& out) {
  const std::vector<FacePrint>& recorded = *record.faces;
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
  std::vector<FacePrint> suspect_faces;
  std::vector<brep::PrintedFace> printed =
      frames ? brep::print_face_instances(suspect, record.model_size,
                                          [&](const brep::FacePlacement& at) -> std::optional<brep::Similarity> {
                                            return frames->to_part(at);
                                          })
             : brep::print_faces(suspect, record.model_size, to_cover);
  for (brep::PrintedFace& f : printed) {
    f.print.entity = entity_of(f.face);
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

}  // namespace knotmark::brep
