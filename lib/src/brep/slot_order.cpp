// The canonical slot order: a depth-first forest over the located faces by their keys, each face's
// surface and then its edges' curves (docs/brep.md, "Order"; candidates.h).
#include <BRepGProp.hxx>
#include <BRep_Tool.hxx>
#include <GProp_GProps.hxx>
#include <GeomAdaptor_Surface.hxx>
#include <TopExp.hxx>
#include <TopoDS.hxx>

#include <algorithm>
#include <array>
#include <cmath>
#include <numeric>

#include "brep/candidates.h"

namespace knotmark::brep {

std::int64_t quantized(double x, double quantum) { return static_cast<std::int64_t>(std::llround(x / quantum)); }

FaceMeasure face_measure(const TopoDS_Face& f) {
  GProp_GProps props;
  BRepGProp::SurfaceProperties(f, props);
  TopLoc_Location loc;
  const Handle(Geom_Surface) s = BRep_Tool::Surface(f, loc);
  return {props.Mass(), props.CentreOfMass(), s.IsNull() ? -1 : std::int64_t(GeomAdaptor_Surface(unwrap(s)).GetType())};
}

namespace {

using Key = std::array<std::int64_t, 6>;

Key face_key(const FaceMeasure& m, const gp_Pnt& model_centre, double size) {
  const gp_Pnt& c = m.centre;
  const double lq = size * order_quantum_rel;
  // Larger faces first; then surface kind; then distance from the model centre; then position.
  return {-quantized(m.area, lq * size), m.kind,           quantized(c.Distance(model_centre), lq),
          quantized(c.X(), lq),            quantized(c.Y(), lq), quantized(c.Z(), lq)};
}

Key edge_key(const TopoDS_Edge& e, const gp_Pnt& model_centre, double size) {
  GProp_GProps props;
  BRepGProp::LinearProperties(e, props);
  const gp_Pnt c = props.CentreOfMass();
  const double lq = size * order_quantum_rel;
  return {-quantized(props.Mass(), lq), quantized(c.Distance(model_centre), lq),
          quantized(c.X(), lq),         quantized(c.Y(), lq), quantized(c.Z(), lq), 0};
}

/// Indices 0..n-1 sorted by key, ties by index (exploration order; see docs/brep.md).
std::vector<int> sorted_by(const std::vector<Key>& keys) {
  std::vector<int> order(keys.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return keys[a] < keys[b]; });
  return order;
}

/// Each located face's neighbours through shared edges, by rank of their keys.
std::vector<std::vector<int>> neighbours_by_rank(const TopoDS_Shape& shape, const TopTools_IndexedMapOfShape& faces,
                                                 const std::vector<Key>& fkeys) {
  const int nf = faces.Extent();
  std::vector<int> rank(static_cast<std::size_t>(nf));
  {
    std::vector<int> order = sorted_by(fkeys);
    for (int r = 0; r < nf; ++r) rank[std::size_t(order[std::size_t(r)])] = r;
  }
  TopTools_IndexedDataMapOfShapeListOfShape edge_faces;
  TopExp::MapShapesAndAncestors(shape, TopAbs_EDGE, TopAbs_FACE, edge_faces);
  std::vector<std::vector<int>> neighbours(static_cast<std::size_t>(nf));
  for (int e = 1; e <= edge_faces.Extent(); ++e) {
    std::vector<int> adj;
    for (const TopoDS_Shape& f : edge_faces(e)) adj.push_back(faces.FindIndex(f) - 1);
    for (int a : adj)
      for (int b : adj)
        if (a != b && a >= 0 && b >= 0) neighbours[std::size_t(a)].push_back(b);
  }
  for (auto& n : neighbours) {
    std::sort(n.begin(), n.end(), [&](int a, int b) { return rank[std::size_t(a)] < rank[std::size_t(b)]; });
    n.erase(std::unique(n.begin(), n.end()), n.end());
  }
  return neighbours;
}

/// The edges of `s` (each located edge once) sorted by their keys.
std::vector<TopoDS_Edge> edges_in_order(const TopoDS_Shape& s, const gp_Pnt& centre, double key_size) {
  std::vector<TopoDS_Edge> es;
  std::vector<Key> keys;
  TopTools_IndexedMapOfShape m;
  TopExp::MapShapes(s, TopAbs_EDGE, m);
  for (int i = 1; i <= m.Extent(); ++i) {
    es.push_back(TopoDS::Edge(m(i)));
    keys.push_back(edge_key(es.back(), centre, key_size));
  }
  std::vector<TopoDS_Edge> out;
  for (int i : sorted_by(keys)) out.push_back(es[std::size_t(i)]);
  return out;
}

}  // namespace

void add_in_order(const Candidates& candidates, const TopoDS_Shape& shape, const TopTools_IndexedMapOfShape& faces,
                  const std::vector<FaceMeasure>& measures, const gp_Pnt& centre, double key_size, Model& model) {
  Survey& survey = model.survey;
  const int nf = faces.Extent();
  std::vector<Key> fkeys(static_cast<std::size_t>(nf));
  for (int i = 0; i < nf; ++i) fkeys[std::size_t(i)] = face_key(measures[std::size_t(i)], centre, key_size);
  const std::vector<std::vector<int>> neighbours = neighbours_by_rank(shape, faces, fkeys);

  std::vector<int> primitive_of_surface(candidates.surfaces.size(), -1), primitive_of_curve(candidates.curves.size(), -1);
  auto add_surface_slots = [&](std::size_t si) {
    const Candidate& c = candidates.surfaces[si];
    if (!c.markable() || primitive_of_surface[si] >= 0) return;
    primitive_of_surface[si] = int(model.primitives.size());
    const std::size_t index = model.primitives.size();
    model.primitives.push_back(c.p);
    if (!c.problem[0]) { survey.record.slots.push_back({SlotKind::surface_u, index}); ++survey.surface_slots; }
    if (!c.problem[1]) { survey.record.slots.push_back({SlotKind::surface_v, index}); ++survey.surface_slots; }
  };
  auto add_curve_slot = [&](std::size_t ci) {
    const Candidate& c = candidates.curves[ci];
    if (!c.markable() || primitive_of_curve[ci] >= 0) return;
    primitive_of_curve[ci] = int(model.primitives.size());
    survey.record.slots.push_back({SlotKind::curve, model.primitives.size()});
    ++survey.curve_slots;
    model.primitives.push_back(c.p);
  };
  auto visit = [&](int fi) {
    const TopoDS_Face face = TopoDS::Face(faces(fi + 1));
    TopLoc_Location loc;
    const Handle(Geom_Surface) stored = BRep_Tool::Surface(face, loc);
    if (!stored.IsNull()) {
      auto it = candidates.surface_index.find(unwrap(stored).get());
      if (it != candidates.surface_index.end()) add_surface_slots(it->second);
    }
    for (const TopoDS_Edge& e : edges_in_order(face, centre, key_size)) {
      auto it = candidates.edge_curve.find(e.TShape().get());
      if (it != candidates.edge_curve.end()) add_curve_slot(it->second);
    }
  };

  std::vector<bool> visited(static_cast<std::size_t>(nf), false);
  for (int root : sorted_by(fkeys)) {
    if (visited[std::size_t(root)]) continue;
    std::vector<int> stack{root};
    while (!stack.empty()) {
      const int f = stack.back();
      stack.pop_back();
      if (visited[std::size_t(f)]) continue;
      visited[std::size_t(f)] = true;
      visit(f);
      const auto& n = neighbours[std::size_t(f)];
      for (auto it = n.rbegin(); it != n.rend(); ++it)
        if (!visited[std::size_t(*it)]) stack.push_back(*it);
    }
  }
  // Free edges (in no face), by key.
  for (const TopoDS_Edge& e : edges_in_order(shape, centre, key_size)) {
    auto it = candidates.edge_curve.find(e.TShape().get());
    if (it != candidates.edge_curve.end()) add_curve_slot(it->second);
  }
}

}  // namespace knotmark::brep
