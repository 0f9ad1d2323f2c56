// The nets of a shape: its B-spline surfaces and curves by shared handle, with their faces,
// edges and edge uses (candidates.h).
#include <BRep_Tool.hxx>
#include <TopExp.hxx>
#include <TopExp_Explorer.hxx>
#include <TopoDS.hxx>

#include <algorithm>
#include <string>

#include "brep/candidates.h"

namespace knotmark::brep {

bool Candidate::markable() const {
  if (p.kind == PrimitiveKind::surface) return !p.surface.IsNull() && !(problem[0] && problem[1]);
  return !p.curve.IsNull() && !problem[0];
}

namespace {

/// One surface candidate per basis surface of the unlocated face TShapes, with every edge use of
/// its faces; a placeholder for each other surface.
void gather_surfaces(const TopTools_IndexedMapOfShape& faces, Candidates& out, std::vector<SkippedPrimitive>& skipped,
                     std::map<const TopoDS_TShape*, bool>& face_seen) {
  for (int fi = 1; fi <= faces.Extent(); ++fi) {
    const TopoDS_Face face = TopoDS::Face(faces(fi).Located(TopLoc_Location()).Oriented(TopAbs_FORWARD));
    if (!face_seen.emplace(face.TShape().get(), true).second) continue;
    TopLoc_Location loc;
    const Handle(Geom_Surface) stored = BRep_Tool::Surface(face, loc);
    if (stored.IsNull()) continue;
    const Handle(Geom_Surface) basis = unwrap(stored);
    auto bs = Handle(Geom_BSplineSurface)::DownCast(basis);
    if (bs.IsNull()) {
      if (out.surface_index.emplace(basis.get(), out.surfaces.size()).second) {
        skipped.push_back({std::string("surface (") + basis->DynamicType()->Name() + ")", SkipReason::not_bspline});
        out.surfaces.emplace_back();  // placeholder keeps indices aligned; never markable
        out.surfaces.back().problem[0] = out.surfaces.back().problem[1] = SkipReason::not_bspline;
      }
    } else {
      auto [it, fresh] = out.surface_index.emplace(bs.get(), out.surfaces.size());
      if (fresh) {
        Candidate c;
        c.p.kind = PrimitiveKind::surface;
        c.p.surface = bs;
        c.problem[0] = direction_problem(*bs, true);
        c.problem[1] = direction_problem(*bs, false);
        out.surfaces.push_back(std::move(c));
      }
      out.surfaces[it->second].p.faces.push_back(face);
    }
    for (TopExp_Explorer ex(face, TopAbs_EDGE); ex.More(); ex.Next()) {
      const TopoDS_Edge edge = TopoDS::Edge(ex.Current());
      const EdgeUse use{edge, face};
      if (!bs.IsNull()) {
        Candidate& c = out.surfaces[out.surface_index.at(bs.get())];
        c.p.uses.push_back(use);
      }
    }
  }
}

/// The uses of every edge TShape: in the B-spline faces, and in the other faces too, since the
/// pcurves there follow a curve map as well. Each use once (a seam appears twice in its face).
std::map<const TopoDS_TShape*, std::vector<EdgeUse>> edge_uses(const TopTools_IndexedMapOfShape& faces,
                                                               const Candidates& out,
                                                               std::map<const TopoDS_TShape*, bool>& face_seen) {
  std::map<const TopoDS_TShape*, std::vector<EdgeUse>> uses_of_edge;
  for (const Candidate& c : out.surfaces)
    for (const EdgeUse& u : c.p.uses) uses_of_edge[u.edge.TShape().get()].push_back(u);
  for (int fi = 1; fi <= faces.Extent(); ++fi) {
    const TopoDS_Face face = TopoDS::Face(faces(fi).Located(TopLoc_Location()).Oriented(TopAbs_FORWARD));
    TopLoc_Location loc;
    const Handle(Geom_Surface) stored = BRep_Tool::Surface(face, loc);
    if (stored.IsNull() || !Handle(Geom_BSplineSurface)::DownCast(unwrap(stored)).IsNull()) continue;
    if (face_seen[face.TShape().get()] == false) continue;
    face_seen[face.TShape().get()] = false;  // visit each non-B-spline face TShape once here
    for (TopExp_Explorer ex(face, TopAbs_EDGE); ex.More(); ex.Next())
      uses_of_edge[ex.Current().TShape().get()].push_back({TopoDS::Edge(ex.Current()), face});
  }
  for (auto& [tshape, list] : uses_of_edge) {
    std::vector<EdgeUse> unique;
    for (const EdgeUse& u : list) {
      bool dup = std::any_of(unique.begin(), unique.end(), [&](const EdgeUse& o) {
        return o.face.IsSame(u.face) && o.edge.Location().IsEqual(u.edge.Location());
      });
      if (!dup) unique.push_back(u);
    }
    list = std::move(unique);
  }
  return uses_of_edge;
}

/// A surface's edge uses, each once.
void deduplicate_uses(Candidates& out) {
  for (Candidate& c : out.surfaces) {
    std::vector<EdgeUse> unique;
    for (const EdgeUse& u : c.p.uses) {
      bool dup = std::any_of(unique.begin(), unique.end(), [&](const EdgeUse& o) {
        return o.face.IsSame(u.face) && o.edge.IsSame(u.edge);
      });
      if (!dup) unique.push_back(u);
    }
    c.p.uses = std::move(unique);
  }
}

/// One curve candidate per basis curve of the edge TShapes, with its edges and their uses; a
/// placeholder for each other curve; degenerate edges and edges without a curve are skipped.
void gather_curves(const TopoDS_Shape& shape, const std::map<const TopoDS_TShape*, std::vector<EdgeUse>>& uses_of_edge,
                   Candidates& out, std::vector<SkippedPrimitive>& skipped) {
  std::map<const Standard_Transient*, std::size_t> curve_index;
  std::map<const TopoDS_TShape*, bool> edge_seen;
  TopTools_IndexedMapOfShape all_edges;
  TopExp::MapShapes(shape, TopAbs_EDGE, all_edges);
  for (int ei = 1; ei <= all_edges.Extent(); ++ei) {
    const TopoDS_Edge located = TopoDS::Edge(all_edges(ei));
    const TopoDS_TShape* ts = located.TShape().get();
    if (!edge_seen.emplace(ts, true).second) continue;
    auto uit = uses_of_edge.find(ts);
    const TopoDS_Edge edge = uit != uses_of_edge.end() && !uit->second.empty()
                                 ? uit->second.front().edge
                                 : TopoDS::Edge(located.Located(TopLoc_Location()));
    if (BRep_Tool::Degenerated(edge)) {
      skipped.push_back({"degenerate edge", SkipReason::degenerate_edge});
      continue;
    }
    TopLoc_Location loc;
    double f = 0, l = 0;
    const Handle(Geom_Curve) stored = BRep_Tool::Curve(edge, loc, f, l);
    if (stored.IsNull()) {
      skipped.push_back({"edge without 3D curve", SkipReason::degenerate_edge});
      continue;
    }
    const Handle(Geom_Curve) basis = unwrap(stored);
    auto bc = Handle(Geom_BSplineCurve)::DownCast(basis);
    if (bc.IsNull()) {
      if (curve_index.emplace(basis.get(), out.curves.size()).second) {
        skipped.push_back({std::string("curve (") + basis->DynamicType()->Name() + ")", SkipReason::not_bspline});
        out.curves.emplace_back();
        out.curves.back().problem[0] = SkipReason::not_bspline;
      }
      continue;
    }
    auto [it, fresh] = curve_index.emplace(bc.get(), out.curves.size());
    if (fresh) {
      Candidate c;
      c.p.kind = PrimitiveKind::curve;
      c.p.curve = bc;
      c.problem[0] = curve_problem(*bc);
      out.curves.push_back(std::move(c));
    }
    Candidate& c = out.curves[it->second];
    c.p.edges.push_back(edge);
    out.edge_curve[ts] = it->second;
    if (uit != uses_of_edge.end())
      for (const EdgeUse& u : uit->second) c.p.uses.push_back(u);
  }
}

}  // namespace

Candidates gather_candidates(const TopoDS_Shape& shape, const TopTools_IndexedMapOfShape& faces,
                             std::vector<SkippedPrimitive>& skipped) {
  Candidates out;
  std::map<const TopoDS_TShape*, bool> face_seen;  // true once gathered, false once its edges' uses are
  gather_surfaces(faces, out, skipped, face_seen);
  const auto uses_of_edge = edge_uses(faces, out, face_seen);
  deduplicate_uses(out);
  gather_curves(shape, uses_of_edge, out, skipped);
  return out;
}

}  // namespace knotmark::brep
