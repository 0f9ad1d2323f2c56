// The survey of a shape (discover: its nets, their eligibility, the slot order; candidates.h),
// and the records of its primitives.
#include <BRepBndLib.hxx>
#include <BRepGProp.hxx>
#include <BRep_Tool.hxx>
#include <Bnd_Box.hxx>
#include <GProp_GProps.hxx>
#include <Geom2d_TrimmedCurve.hxx>
#include <Geom_RectangularTrimmedSurface.hxx>
#include <Geom_TrimmedCurve.hxx>
#include <TopExp.hxx>
#include <TopExp_Explorer.hxx>
#include <TopTools_IndexedMapOfShape.hxx>
#include <TopoDS.hxx>
#include <TopoDS_Vertex.hxx>

#include <algorithm>
#include <array>
#include <cmath>
#include <map>

#include "brep/candidates.h"
#include "brep/model.h"
#include "brep/occt_guard.h"
#include "brep/parallel.h"

namespace knotmark::brep {

Handle(Geom_Surface) unwrap(Handle(Geom_Surface) s) {
  while (auto rts = Handle(Geom_RectangularTrimmedSurface)::DownCast(s)) s = rts->BasisSurface();
  return s;
}
Handle(Geom_Curve) unwrap(Handle(Geom_Curve) c) {
  while (auto t = Handle(Geom_TrimmedCurve)::DownCast(c)) c = t->BasisCurve();
  return c;
}
Handle(Geom2d_Curve) unwrap(Handle(Geom2d_Curve) c) {
  while (auto t = Handle(Geom2d_TrimmedCurve)::DownCast(c)) c = t->BasisCurve();
  return c;
}

double model_size(const TopoDS_Shape& shape) {
  // The box of the vertices: a mark never moves them, so cover, stego and any re-read of either
  // agree bit for bit (the optimal box of the faces depends on their parameterization, enough to
  // shift the fingerprint quantum, and it is slow). Shapes without vertices use the faces' box.
  Bnd_Box box;
  for (TopExp_Explorer ex(shape, TopAbs_VERTEX); ex.More(); ex.Next())
    box.Add(BRep_Tool::Pnt(TopoDS::Vertex(ex.Current())));
  if (box.IsVoid()) BRepBndLib::Add(shape, box, Standard_False);
  if (box.IsVoid()) return 0;
  return std::sqrt(box.SquareExtent());
}

KnotVector u_knots(const Geom_BSplineSurface& s) {
  KnotVector k;
  k.degree = s.UDegree();
  for (int i = 1; i <= s.NbUKnots(); ++i) {
    k.knots.push_back(s.UKnot(i));
    k.mults.push_back(s.UMultiplicity(i));
  }
  return k;
}
KnotVector v_knots(const Geom_BSplineSurface& s) {
  KnotVector k;
  k.degree = s.VDegree();
  for (int i = 1; i <= s.NbVKnots(); ++i) {
    k.knots.push_back(s.VKnot(i));
    k.mults.push_back(s.VMultiplicity(i));
  }
  return k;
}
KnotVector knots_of(const Geom_BSplineCurve& c) {
  KnotVector k;
  k.degree = c.Degree();
  for (int i = 1; i <= c.NbKnots(); ++i) {
    k.knots.push_back(c.Knot(i));
    k.mults.push_back(c.Multiplicity(i));
  }
  return k;
}
WeightGrid weights_of(const Geom_BSplineSurface& s) {
  WeightGrid g;
  g.rows = std::size_t(s.NbUPoles());
  g.cols = std::size_t(s.NbVPoles());
  g.w.reserve(g.rows * g.cols);
  const bool rational = s.IsURational() || s.IsVRational();
  for (int i = 1; i <= s.NbUPoles(); ++i)
    for (int j = 1; j <= s.NbVPoles(); ++j) g.w.push_back(rational ? s.Weight(i, j) : 1.0);
  return g;
}
WeightGrid weights_of(const Geom_BSplineCurve& c) {
  WeightGrid g;
  g.rows = std::size_t(c.NbPoles());
  g.cols = 1;
  for (int i = 1; i <= c.NbPoles(); ++i) g.w.push_back(c.IsRational() ? c.Weight(i) : 1.0);
  return g;
}

PrimitiveRecord record_of(const Primitive& p, double size) {
  PrimitiveRecord r;
  r.kind = p.kind;
  NetPrint np;
  if (p.kind == PrimitiveKind::surface) {
    np = print_surface(*p.surface, size);
    r.u = u_knots(*p.surface);
    r.v = v_knots(*p.surface);
    r.weights = weights_of(*p.surface);
    const RepeatedRows rr = repeated_rows(*p.surface);
    r.repeated_u = rr.u;
    r.repeated_v = rr.v;
  } else {
    np = print_curve(*p.curve, size);
    r.u = knots_of(*p.curve);
    r.weights = weights_of(*p.curve);
  }
  r.fingerprint = np.fingerprint;
  r.orientation = np.orientations.front();
  r.sample_poles = std::move(np.samples);
  std::vector<TopoDS_Shape> owners;
  for (const TopoDS_Face& f : p.faces) owners.push_back(f);
  for (const TopoDS_Edge& e : p.edges) owners.push_back(e);
  r.anchor = anchor_of(owners);
  return r;
}

std::array<double, 3> anchor_of(const std::vector<TopoDS_Shape>& shapes) {
  std::array<double, 3> sum{0, 0, 0};
  std::size_t n = 0;
  std::map<const TopoDS_TShape*, bool> seen;
  for (const TopoDS_Shape& s : shapes)
    for (TopExp_Explorer ex(s.Located(TopLoc_Location()), TopAbs_VERTEX); ex.More(); ex.Next()) {
      if (!seen.emplace(ex.Current().TShape().get(), true).second) continue;
      const gp_Pnt p = BRep_Tool::Pnt(TopoDS::Vertex(ex.Current()));
      sum[0] += p.X(); sum[1] += p.Y(); sum[2] += p.Z();
      ++n;
    }
  if (n > 0)
    for (double& x : sum) x /= double(n);
  return sum;
}

namespace {

using Placement = std::array<double, 12>;

Placement placement_of(const TopLoc_Location& loc) {
  const gp_Trsf t = loc.Transformation();
  Placement m{};
  for (int r = 1; r <= 3; ++r)
    for (int c = 1; c <= 4; ++c) m[std::size_t((r - 1) * 4 + c - 1)] = t.Value(r, c);
  return m;
}

/// Appends `m` unless `list` holds it already (first seen first).
void add_distinct(std::vector<Placement>& list, const Placement& m) {
  if (std::find(list.begin(), list.end(), m) == list.end()) list.push_back(m);
}

}  // namespace

void record_instances(const TopoDS_Shape& shape, Model& model) {
  std::map<const TopoDS_TShape*, std::size_t> owner;  // face or edge TShape -> primitive
  for (std::size_t i = 0; i < model.primitives.size(); ++i) {
    for (const TopoDS_Face& f : model.primitives[i].faces) owner.emplace(f.TShape().get(), i);
    for (const TopoDS_Edge& e : model.primitives[i].edges) owner.emplace(e.TShape().get(), i);
  }
  std::vector<std::vector<Placement>> instances(model.primitives.size());
  std::vector<Placement> distinct;
  auto add = [&](const TopoDS_Shape& located) {
    auto it = owner.find(located.TShape().get());
    if (it == owner.end()) return;
    const Placement m = placement_of(located.Location());
    add_distinct(instances[it->second], m);
    if (distinct.size() < 2) add_distinct(distinct, m);
  };
  // TopExp::MapShapes keeps every located occurrence (same TShape, other location) apart.
  TopTools_IndexedMapOfShape faces, edges;
  TopExp::MapShapes(shape, TopAbs_FACE, faces);
  TopExp::MapShapes(shape, TopAbs_EDGE, edges);
  for (int i = 1; i <= faces.Extent(); ++i) add(faces(i));
  for (int i = 1; i <= edges.Extent(); ++i) add(edges(i));
  if (distinct.size() < 2) return;  // a single part: its frame is the model's, up to one location
  for (std::size_t i = 0; i < instances.size(); ++i) model.survey.record.primitives[i].instances = std::move(instances[i]);
}

StegoNets all_nets(const TopoDS_Shape& shape) {
  StegoNets nets;
  std::map<const Standard_Transient*, std::size_t> surface_at, curve_at;
  std::vector<std::vector<TopoDS_Shape>> surface_owners, curve_owners;
  std::map<const TopoDS_TShape*, bool> seen_shape;
  TopTools_IndexedMapOfShape faces, edges;
  TopExp::MapShapes(shape, TopAbs_FACE, faces);
  TopExp::MapShapes(shape, TopAbs_EDGE, edges);
  std::map<const TopoDS_TShape*, std::vector<Placement>> placed_at;  // located occurrences
  auto note_placement = [&](const TopoDS_Shape& located) {
    add_distinct(placed_at[located.TShape().get()], placement_of(located.Location()));
  };
  for (int i = 1; i <= faces.Extent(); ++i) note_placement(faces(i));
  for (int i = 1; i <= edges.Extent(); ++i) note_placement(edges(i));
  for (int i = 1; i <= faces.Extent(); ++i) {
    const TopoDS_Face f = TopoDS::Face(faces(i).Located(TopLoc_Location()));
    if (!seen_shape.emplace(f.TShape().get(), true).second) continue;
    TopLoc_Location loc;
    Handle(Geom_Surface) s = BRep_Tool::Surface(f, loc);
    if (s.IsNull()) continue;
    auto b = Handle(Geom_BSplineSurface)::DownCast(unwrap(s));
    if (b.IsNull()) continue;
    auto [it, fresh] = surface_at.emplace(b.get(), nets.surfaces.size());
    if (fresh) { nets.surfaces.push_back(b); surface_owners.emplace_back(); }
    surface_owners[it->second].push_back(f);
  }
  for (int i = 1; i <= edges.Extent(); ++i) {
    const TopoDS_Edge e = TopoDS::Edge(edges(i).Located(TopLoc_Location()));
    if (!seen_shape.emplace(e.TShape().get(), true).second) continue;
    TopLoc_Location loc;
    double f = 0, l = 0;
    Handle(Geom_Curve) c = BRep_Tool::Curve(e, loc, f, l);
    if (c.IsNull()) continue;
    auto b = Handle(Geom_BSplineCurve)::DownCast(unwrap(c));
    if (b.IsNull()) continue;
    auto [it, fresh] = curve_at.emplace(b.get(), nets.curves.size());
    if (fresh) { nets.curves.push_back(b); curve_owners.emplace_back(); }
    curve_owners[it->second].push_back(e);
  }
  for (const auto& o : surface_owners) nets.anchors.push_back(anchor_of(o));
  for (const auto& o : curve_owners) nets.anchors.push_back(anchor_of(o));
  for (const auto* owners : {&surface_owners, &curve_owners})
    for (const auto& o : *owners) {
      std::vector<Placement> all;
      for (const TopoDS_Shape& s : o)
        for (const Placement& m : placed_at[s.TShape().get()]) add_distinct(all, m);
      nets.placements.push_back(std::move(all));
    }
  return nets;
}

Result<Model> discover(const TopoDS_Shape& shape, const OffsetCode& code) {
  if (shape.IsNull()) return fail(Errc::invalid_argument, "survey: null shape");
  Model model;
  Survey& sv = model.survey;
  const double size = model_size(shape);
  sv.record.model_size = size;
  const double key_size = size > 0 ? size : 1.0;
  TopTools_IndexedMapOfShape faces;  // located: the order's forest runs over them
  TopExp::MapShapes(shape, TopAbs_FACE, faces);

  Candidates candidates = gather_candidates(shape, faces, sv.skipped);
  rule_out_surface_pcurves(candidates);
  // The costly parts, independent of each other and only reading the shape, run side by side:
  // each curve's same-parameter and crossing tests, the model's area centre and each face's area
  // and centre (its order key), every result in its own place.
  std::vector<Candidate*> to_check;
  for (Candidate& c : candidates.curves)
    if (c.markable()) to_check.push_back(&c);
  GProp_GProps whole;
  std::vector<FaceMeasure> measures(static_cast<std::size_t>(faces.Extent()));
  // Two groups, each on one thread, not one queue of small tasks: BRepLib_CheckCurveOnSurface
  // opens an OCCT error handler per evaluation, and OCCT 7.6 keeps those on one mutex-guarded
  // list, so two threads in curve tests at once wait on each other.
  run_parallel(2, [&](std::size_t group) {
    if (group == 0) {
      for (Candidate* c : to_check) check_curve_uses(*c);
      return;
    }
    BRepGProp::SurfaceProperties(shape, whole);
    for (std::size_t f = 0; f < measures.size(); ++f) measures[f] = face_measure(TopoDS::Face(faces(int(f) + 1)));
  });
  const gp_Pnt centre = whole.Mass() > 0 ? whole.CentreOfMass() : gp_Pnt();
  rule_out_unreachable(candidates, code);
  rule_out_duplicates(candidates, size, key_size);
  list_ruled_out(candidates, sv.skipped);

  add_in_order(candidates, shape, faces, measures, centre, key_size, model);
  for (const Primitive& p : model.primitives) sv.record.primitives.push_back(record_of(p, size));
  record_instances(shape, model);
  return model;
}

}  // namespace knotmark::brep

namespace knotmark {

const char* to_string(SkipReason reason) noexcept {
  switch (reason) {
    case SkipReason::not_bspline: return "not a B-spline";
    case SkipReason::periodic: return "periodic";
    case SkipReason::closed: return "closed";
    case SkipReason::unclamped: return "unclamped";
    case SkipReason::degenerate_edge: return "degenerate edge";
    case SkipReason::pcurve_not_exact: return "pcurve without exact image";
    case SkipReason::pcurve_degree_high: return "pcurve degree too high";
    case SkipReason::edge_not_same_parameter: return "edge not same-parameter";
    case SkipReason::reference_near_end: return "reference knot near the end";
    case SkipReason::duplicate_net: return "duplicate net";
    case SkipReason::not_spliceable: return "STEP entity not rewritable alone";
    case SkipReason::crossing_wire: return "edge crossing its wire";
  }
  return "?";
}

std::size_t Survey::skipped_for(SkipReason reason) const noexcept {
  return std::size_t(std::count_if(skipped.begin(), skipped.end(),
                                   [&](const SkippedPrimitive& s) { return s.reason == reason; }));
}

Result<Survey> survey(const TopoDS_Shape& shape, const OffsetCode& code) {
  return occt::guarded("survey", [&]() -> Result<Survey> {
    auto m = brep::discover(shape, code);
    if (!m) return fail(m.error().code, m.error().message);
    return std::move(m->survey);
  });
}

Result<CoverRecord> make_record(const TopoDS_Shape& shape, const OffsetCode& code) {
  auto s = survey(shape, code);
  if (!s) return fail(s.error().code, s.error().message);
  return std::move(s->record);
}

}  // namespace knotmark
