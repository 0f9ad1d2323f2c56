// The correspondence of a model onto a deep copy of its shape, by sub-shape position.
#include "brep/carry_over.h"

#include <BRep_Tool.hxx>
#include <NCollection_DataMap.hxx>
#include <TopExp.hxx>
#include <TopExp_Explorer.hxx>
#include <TopTools_IndexedMapOfShape.hxx>
#include <TopTools_ShapeMapHasher.hxx>
#include <TopoDS.hxx>

#include <map>

namespace knotmark::brep {

std::optional<Model> carried_over(const Model& model, const TopoDS_Shape& from, const TopoDS_Shape& to) {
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
  Model out;
  out.survey = model.survey;
  for (const Primitive& p : model.primitives) {
    Primitive q;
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
    for (const EdgeUse& u : p.uses) {
      auto g = edge(u.edge);
      auto h = face(u.face);
      if (!g || !h) return std::nullopt;
      q.uses.push_back({*g, *h});
    }
    TopLoc_Location loc;
    if (p.kind == PrimitiveKind::surface) {
      if (q.faces.empty()) return std::nullopt;
      const Handle(Geom_Surface) s = BRep_Tool::Surface(q.faces.front(), loc);
      q.surface = Handle(Geom_BSplineSurface)::DownCast(s.IsNull() ? s : unwrap(s));
      if (q.surface.IsNull()) return std::nullopt;
    } else {
      if (q.edges.empty()) return std::nullopt;
      double f = 0, l = 0;
      const Handle(Geom_Curve) c = BRep_Tool::Curve(q.edges.front(), loc, f, l);
      q.curve = Handle(Geom_BSplineCurve)::DownCast(c.IsNull() ? c : unwrap(c));
      if (q.curve.IsNull()) return std::nullopt;
    }
    out.primitives.push_back(std::move(q));
  }
  return out;
}

}  // namespace knotmark::brep
