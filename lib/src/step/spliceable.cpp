// Which primitives the splice can rewrite alone: the load keeps only those, in both modes.
#include <cstdint>
#include <map>
#include <set>
#include <string>
#include <vector>

#include "step/load.h"
#include "step/mark_text.h"

namespace knotmark::step {

namespace {

std::uint64_t entity_id(const ReadModel& read, const brep::Primitive& p) {
  if (p.kind == PrimitiveKind::surface) {
    for (const TopoDS_Face& f : p.faces)
      if (const int* id = read.face_surface_id.Seek(topology_key(f))) return std::uint64_t(*id);
  } else {
    for (const TopoDS_Edge& e : p.edges)
      if (const int* id = read.edge_curve_id.Seek(topology_key(e))) return std::uint64_t(*id);
  }
  return 0;
}

// The surface entity of the primitive, or of a face along one of its edges, that has a collapsed
// side and no pcurve (singular_without_pcurves); 0 when there is none.
std::uint64_t singular_face_surface(const Loaded& l, const brep::Primitive& p, std::map<std::uint64_t, bool>& known) {
  std::vector<TopoDS_Face> faces = p.faces;
  if (p.kind == PrimitiveKind::curve)
    for (const brep::EdgeUse& u : p.uses) faces.push_back(u.face);
  for (const TopoDS_Face& f : faces)
    if (const int* id = l.read.face_surface_id.Seek(topology_key(f))) {
      auto it = known.find(std::uint64_t(*id));
      if (it == known.end())
        it = known.emplace(std::uint64_t(*id), singular_without_pcurves(l.file, l.refs, std::uint64_t(*id))).first;
      if (it->second) return it->first;
    }
  return 0;
}

}  // namespace

// A primitive is dropped for no entity, an entity shared with another primitive, or one whose
// users depend on its parameterization. Both modes use the same primitives, so that a cover reads
// the same record whatever the mode.
void keep_spliceable(Loaded& l) {
  const References& refs = l.refs;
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
    else if (auto ok = splice_eligible(l.file, refs, id, surface ? BsplineKind::surface : BsplineKind::curve,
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

}  // namespace knotmark::step
