// Primitives of a shape and their canonical slot order (docs/brep.md, "Order").
#include <BRepAdaptor_Curve.hxx>
#include <BRepBndLib.hxx>
#include <BndLib_Add2dCurve.hxx>
#include <Bnd_Box2d.hxx>
#include <Geom2dAdaptor_Curve.hxx>
#include <Geom2dInt_GInter.hxx>
#include <IntRes2d_Domain.hxx>
#include <IntRes2d_IntersectionPoint.hxx>
#include <IntRes2d_IntersectionSegment.hxx>
#include <BRepGProp.hxx>
#include <TopoDS_Edge.hxx>
#include <TopoDS_Face.hxx>
#include <BRepLib_CheckCurveOnSurface.hxx>
#include <BRep_Tool.hxx>
#include <Bnd_Box.hxx>
#include <GProp_GProps.hxx>
#include <Geom2d_BSplineCurve.hxx>
#include <Geom2d_BezierCurve.hxx>
#include <Geom2d_Line.hxx>
#include <Geom2d_TrimmedCurve.hxx>
#include <GeomAdaptor_Surface.hxx>
#include <Standard_Failure.hxx>
#include <Geom_Plane.hxx>
#include <Geom_RectangularTrimmedSurface.hxx>
#include <Geom_TrimmedCurve.hxx>
#include <TopExp.hxx>
#include <TopExp_Explorer.hxx>
#include <TopTools_IndexedDataMapOfShapeListOfShape.hxx>
#include <TopTools_IndexedMapOfShape.hxx>
#include <TopoDS.hxx>
#include <TopoDS_Vertex.hxx>

#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <numeric>
#include <optional>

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

namespace {

/// OCCT's maximum B-spline degree (Geom_BSplineCurve::MaxDegree()); a pcurve of degree q becomes
/// degree 2q under a surface map (DESIGN rule 4).
constexpr int occt_max_degree = 25;
/// Closure test as ShapeCustom_Surface::ConvertToPeriodic does it on re-read (Precision::Confusion()).
constexpr double closure_tolerance = 1e-7;
/// Order keys are rounded to this fraction of the model size (lengths) or its square (areas), so
/// that float noise does not reorder faces; see docs/brep.md for the boundary risk.
constexpr double order_quantum_rel = 1e-6;

const char* surface_type_name(const Handle(Geom_Surface)& s) { return s->DynamicType()->Name(); }

bool rows_coincide(const Geom_BSplineSurface& s, bool along_u) {
  const int n = along_u ? s.NbVPoles() : s.NbUPoles();
  const int last = along_u ? s.NbUPoles() : s.NbVPoles();
  for (int k = 1; k <= n; ++k) {
    const gp_Pnt& a = along_u ? s.Pole(1, k) : s.Pole(k, 1);
    const gp_Pnt& b = along_u ? s.Pole(last, k) : s.Pole(k, last);
    if (a.Distance(b) > closure_tolerance) return false;
  }
  return true;
}

std::optional<SkipReason> direction_problem(const Geom_BSplineSurface& s, bool u) {
  if (u ? s.IsUPeriodic() : s.IsVPeriodic()) return SkipReason::periodic;
  if ((u ? s.IsUClosed() : s.IsVClosed()) || rows_coincide(s, u)) return SkipReason::closed;
  const TColStd_Array1OfInteger& m = u ? s.UMultiplicities() : s.VMultiplicities();
  const int p = u ? s.UDegree() : s.VDegree();
  if (m.First() < p + 1 || m.Last() < p + 1) return SkipReason::unclamped;
  return std::nullopt;
}

std::optional<SkipReason> curve_problem(const Geom_BSplineCurve& c) {
  if (c.IsPeriodic()) return SkipReason::periodic;
  if (c.IsClosed() || c.StartPoint().Distance(c.EndPoint()) <= closure_tolerance) return SkipReason::closed;
  const TColStd_Array1OfInteger& m = c.Multiplicities();
  if (m.First() < c.Degree() + 1 || m.Last() < c.Degree() + 1) return SkipReason::unclamped;
  return std::nullopt;
}

/// Whether a stored pcurve has an exact B-spline form on the same parameter, and its degree.
std::optional<SkipReason> pcurve_problem(const Handle(Geom2d_Curve)& stored, bool surface_mapped) {
  if (stored.IsNull()) return std::nullopt;
  const Handle(Geom2d_Curve) c = unwrap(stored);
  int degree = 0;
  if (c->IsKind(STANDARD_TYPE(Geom2d_Line))) degree = 1;
  else if (auto b = Handle(Geom2d_BSplineCurve)::DownCast(c)) degree = b->Degree();
  else if (auto z = Handle(Geom2d_BezierCurve)::DownCast(c)) degree = z->Degree();
  else return SkipReason::pcurve_not_exact;  // conics change parameter when converted; offsets are approximated
  if (surface_mapped && 2 * degree > occt_max_degree) return SkipReason::pcurve_degree_high;
  return std::nullopt;
}

/// Stored pcurves of an edge use (both of a seam).
std::array<Handle(Geom2d_Curve), 2> stored_pcurves(const EdgeUse& use) {
  TopLoc_Location loc;
  const Handle(Geom_Surface)& s = BRep_Tool::Surface(use.face, loc);
  std::array<Handle(Geom2d_Curve), 2> out;
  double f = 0, l = 0;
  Standard_Boolean stored = Standard_False;
  Handle(Geom2d_Curve) c1 = BRep_Tool::CurveOnSurface(TopoDS::Edge(use.edge.Oriented(TopAbs_FORWARD)), s, loc, f, l, &stored);
  if (stored) out[0] = c1;
  if (BRep_Tool::IsClosed(use.edge, s, loc)) {
    Handle(Geom2d_Curve) c2 =
        BRep_Tool::CurveOnSurface(TopoDS::Edge(use.edge.Oriented(TopAbs_REVERSED)), s, loc, f, l, &stored);
    if (stored && c2 != c1) out[1] = c2;
  }
  return out;
}

bool on_plane(const TopoDS_Face& f) {
  TopLoc_Location loc;
  const Handle(Geom_Surface) s = BRep_Tool::Surface(f, loc);
  return !s.IsNull() && unwrap(s)->IsKind(STANDARD_TYPE(Geom_Plane));
}

/// Samples of the uniform scan in max_scanned_deviation, and the golden-section steps that refine
/// each of its largest samples: BRepCheck looks at 23 parameters, the scan at ten times as many.
constexpr int deviation_samples = 256;
constexpr int deviation_refinements = 3;
constexpr int golden_steps = 48;
/// A curve map moves every parameter, so the deviation at the new samples must stay below the
/// tolerance by more than the rounding of the rewritten pcurve (~1e-15 relative): keep a margin.
constexpr double same_parameter_margin_rel = 1e-9;

/// The largest distance between the edge's 3D curve and its curve on the face at equal parameters,
/// by a uniform scan refined around its largest samples (golden section between their neighbours).
double max_scanned_deviation(const TopoDS_Edge& edge, const TopoDS_Face& face) {
  const BRepAdaptor_Curve c3(edge);
  const BRepAdaptor_Curve c2(edge, face);
  const double f = c3.FirstParameter(), l = c3.LastParameter();
  auto deviation = [&](double t) { return c3.Value(t).Distance(c2.Value(t)); };
  std::vector<std::pair<double, int>> samples;
  for (int i = 0; i <= deviation_samples; ++i)
    samples.push_back({deviation(f + (l - f) * i / deviation_samples), i});
  double best = 0;
  for (const auto& s : samples) best = std::max(best, s.first);
  std::partial_sort(samples.begin(), samples.begin() + deviation_refinements, samples.end(),
                    [](const auto& a, const auto& b) { return a.first > b.first; });
  const double ratio = (std::sqrt(5.0) - 1) / 2;
  for (int k = 0; k < deviation_refinements; ++k) {
    const int i = samples[std::size_t(k)].second;
    double a = f + (l - f) * std::max(i - 1, 0) / deviation_samples;
    double b = f + (l - f) * std::min(i + 1, deviation_samples) / deviation_samples;
    double x1 = b - ratio * (b - a), x2 = a + ratio * (b - a);
    double d1 = deviation(x1), d2 = deviation(x2);
    for (int step = 0; step < golden_steps; ++step) {
      if (d1 > d2) { b = x2; x2 = x1; d2 = d1; x1 = b - ratio * (b - a); d1 = deviation(x1); }
      else { a = x1; x1 = x2; d1 = d2; x2 = a + ratio * (b - a); d2 = deviation(x2); }
    }
    best = std::max({best, d1, d2});
  }
  return best;
}

/// Whether the edge's pcurve on the face stays within the edge tolerance of its 3D curve everywhere.
/// BRepCheck only samples 23 parameters, which a curve map moves; BRepLib_CheckCurveOnSurface
/// optimises locally and may stop short of the maximum (soarm100__Wrist_Roll_Pitch_08i: 8.70818e-6
/// found against a tolerance of 8.70819e-6, while the deviation reaches 8.70862e-6 between its
/// samples; marked, BRepCheck's samples landed there). So a uniform scan refines it.
///
/// The verdict is a conjunction of the check and the scans, each only reading the shape, so their
/// order cannot change it. The scan runs first: it costs about a twentieth of the check and, on
/// the corpus, rejects every edge the check rejects (90 of 455 checks on cornetta), which then
/// needs no check. Should the scan throw, the old order decides: the check, and the scan again
/// (throwing again, as it did) only if the check passes.
bool truly_same_parameter(const EdgeUse& use) {
  const double limit = BRep_Tool::Tolerance(use.edge) * (1 - same_parameter_margin_rel);
  auto scans_within = [&] {
    for (const TopAbs_Orientation o : {TopAbs_FORWARD, TopAbs_REVERSED}) {
      if (o == TopAbs_REVERSED && !BRep_Tool::IsClosed(use.edge, use.face)) break;
      if (max_scanned_deviation(TopoDS::Edge(use.edge.Oriented(o)), use.face) > limit) return false;
    }
    return true;
  };
  std::optional<bool> scanned;  // empty: the scan threw
  try {
    scanned = scans_within();
  } catch (const Standard_Failure&) {
  }
  if (scanned.has_value() && !*scanned) return false;
  BRepLib_CheckCurveOnSurface check(use.edge, use.face);
  check.Perform();
  if (!check.IsDone()) return false;
  if (check.MaxDistance() > limit) return false;
  return scanned.has_value() || scans_within();
}

/// The intersector's tolerance, as BRepCheck_Wire::SelfIntersect uses it.
constexpr double crossing_tolerance = 1e-10;

/// Whether the edge's pcurve on the face meets a pcurve of its wire (itself included) away from
/// the wire's vertices: a face whose boundary crosses itself in the parameter plane, which
/// BRepCheck may still pass, or not, depending on where its intersector lands. A curve map moves
/// those intersections (koch__Leader_Shoulder_To_Elbow: two edges of a plane face cross 4 mm from
/// either vertex; marked, BRepCheck called the wire self-intersecting).
bool crosses_its_wire(const EdgeUse& use) {
  for (TopExp_Explorer w(use.face, TopAbs_WIRE); w.More(); w.Next()) {
    std::vector<TopoDS_Edge> edges;
    bool ours = false;
    for (TopExp_Explorer e(w.Current(), TopAbs_EDGE); e.More(); e.Next()) {
      edges.push_back(TopoDS::Edge(e.Current()));
      ours = ours || edges.back().IsSame(use.edge);
    }
    if (!ours) continue;
    double a1 = 0, b1 = 0;
    const Handle(Geom2d_Curve) p1 = BRep_Tool::CurveOnSurface(use.edge, use.face, a1, b1);
    if (p1.IsNull()) continue;
    const Geom2dAdaptor_Curve c1(p1, a1, b1);
    Bnd_Box2d box1;
    BndLib_Add2dCurve::Add(c1, crossing_tolerance, box1);
    const IntRes2d_Domain d1(c1.Value(a1), a1, crossing_tolerance, c1.Value(b1), b1, crossing_tolerance);
    const Handle(Geom_Surface) surface = BRep_Tool::Surface(use.face);
    for (const TopoDS_Edge& other : edges) {
      if (BRep_Tool::Degenerated(other)) continue;
      double a2 = 0, b2 = 0;
      const Handle(Geom2d_Curve) p2 = BRep_Tool::CurveOnSurface(other, use.face, a2, b2);
      if (p2.IsNull()) continue;
      const Geom2dAdaptor_Curve c2(p2, a2, b2);
      Bnd_Box2d box2;
      BndLib_Add2dCurve::Add(c2, crossing_tolerance, box2);
      if (box1.IsOut(box2)) continue;
      const IntRes2d_Domain d2(c2.Value(a2), a2, crossing_tolerance, c2.Value(b2), b2, crossing_tolerance);
      Geom2dInt_GInter inter;
      if (other.IsSame(use.edge)) inter.Perform(c1, d1, crossing_tolerance, crossing_tolerance);
      else inter.Perform(c1, d1, c2, d2, crossing_tolerance, crossing_tolerance);
      if (!inter.IsDone()) return true;
      // A crossing counts when it lies inside either curve and away from every vertex of the two
      // edges (their tolerance spheres): BRepCheck's own rule for a self-intersecting wire.
      auto away = [&](const IntRes2d_IntersectionPoint& p) {
        if (p.TransitionOfFirst().PositionOnCurve() != IntRes2d_Middle &&
            p.TransitionOfSecond().PositionOnCurve() != IntRes2d_Middle)
          return false;
        const gp_Pnt at = surface->Value(p.Value().X(), p.Value().Y());
        for (const TopoDS_Edge& e : {use.edge, other})
          for (TopExp_Explorer v(e, TopAbs_VERTEX); v.More(); v.Next()) {
            const TopoDS_Vertex& vx = TopoDS::Vertex(v.Current());
            if (at.Distance(BRep_Tool::Pnt(vx)) <= BRep_Tool::Tolerance(vx)) return false;
          }
        return true;
      };
      for (int i = 1; i <= inter.NbPoints(); ++i)
        if (away(inter.Point(i))) return true;
      for (int i = 1; i <= inter.NbSegments(); ++i) {
        const IntRes2d_IntersectionSegment& seg = inter.Segment(i);
        if ((seg.HasFirstPoint() && away(seg.FirstPoint())) || (seg.HasLastPoint() && away(seg.LastPoint()))) return true;
      }
    }
  }
  return false;
}

using Key = std::array<std::int64_t, 6>;

std::int64_t q(double x, double quantum) { return static_cast<std::int64_t>(std::llround(x / quantum)); }

/// What a face's order key is made of, before the model centre is known.
struct FaceMeasure {
  double area = 0;
  gp_Pnt centre;
  std::int64_t kind = -1;
};

FaceMeasure face_measure(const TopoDS_Face& f) {
  GProp_GProps props;
  BRepGProp::SurfaceProperties(f, props);
  TopLoc_Location loc;
  const Handle(Geom_Surface) s = BRep_Tool::Surface(f, loc);
  return {props.Mass(), props.CentreOfMass(), s.IsNull() ? -1 : std::int64_t(GeomAdaptor_Surface(unwrap(s)).GetType())};
}

Key face_key(const FaceMeasure& m, const gp_Pnt& model_centre, double size) {
  const gp_Pnt& c = m.centre;
  const double lq = size * order_quantum_rel;
  // Larger faces first; then surface kind; then distance from the model centre; then position.
  return {-q(m.area, lq * size), m.kind, q(c.Distance(model_centre), lq), q(c.X(), lq), q(c.Y(), lq), q(c.Z(), lq)};
}

Key edge_key(const TopoDS_Edge& e, const gp_Pnt& model_centre, double size) {
  GProp_GProps props;
  BRepGProp::LinearProperties(e, props);
  const gp_Pnt c = props.CentreOfMass();
  const double lq = size * order_quantum_rel;
  return {-q(props.Mass(), lq), q(c.Distance(model_centre), lq), q(c.X(), lq), q(c.Y(), lq), q(c.Z(), lq), 0};
}

/// Indices 0..n-1 sorted by key, ties by index (exploration order; see docs/brep.md).
std::vector<int> sorted_by(const std::vector<Key>& keys) {
  std::vector<int> order(keys.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return keys[a] < keys[b]; });
  return order;
}

}  // namespace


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

  // Located faces and edges (the forest runs over them), adjacency through shared edges.
  TopTools_IndexedMapOfShape faces;
  TopExp::MapShapes(shape, TopAbs_FACE, faces);
  TopTools_IndexedDataMapOfShapeListOfShape edge_faces;
  TopExp::MapShapesAndAncestors(shape, TopAbs_EDGE, TopAbs_FACE, edge_faces);

  // 1. Primitives by shared handle, over unlocated face and edge TShapes (DESIGN rule 3).
  struct Candidate {
    Primitive p;
    bool open[2] = {false, false};
    std::optional<SkipReason> problem[2];
    std::size_t first_seen = 0;
  };
  std::vector<Candidate> surfaces, curves;
  std::map<const Standard_Transient*, std::size_t> surface_index, curve_index;
  std::map<const TopoDS_TShape*, std::size_t> edge_of_tshape;  // edge TShape -> curve candidate
  std::map<const TopoDS_TShape*, bool> face_seen, edge_seen;

  for (int fi = 1; fi <= faces.Extent(); ++fi) {
    const TopoDS_Face face = TopoDS::Face(faces(fi).Located(TopLoc_Location()).Oriented(TopAbs_FORWARD));
    if (!face_seen.emplace(face.TShape().get(), true).second) continue;
    TopLoc_Location loc;
    const Handle(Geom_Surface) stored = BRep_Tool::Surface(face, loc);
    if (stored.IsNull()) continue;
    const Handle(Geom_Surface) basis = unwrap(stored);
    auto bs = Handle(Geom_BSplineSurface)::DownCast(basis);
    if (bs.IsNull()) {
      if (surface_index.emplace(basis.get(), surfaces.size()).second) {
        sv.skipped.push_back({std::string("surface (") + surface_type_name(basis) + ")", SkipReason::not_bspline});
        surfaces.emplace_back();  // placeholder keeps indices aligned; never markable
        surfaces.back().problem[0] = surfaces.back().problem[1] = SkipReason::not_bspline;
      }
    } else {
      auto [it, fresh] = surface_index.emplace(bs.get(), surfaces.size());
      if (fresh) {
        Candidate c;
        c.p.kind = PrimitiveKind::surface;
        c.p.surface = bs;
        c.problem[0] = direction_problem(*bs, true);
        c.problem[1] = direction_problem(*bs, false);
        surfaces.push_back(std::move(c));
      }
      surfaces[it->second].p.faces.push_back(face);
    }
    for (TopExp_Explorer ex(face, TopAbs_EDGE); ex.More(); ex.Next()) {
      const TopoDS_Edge edge = TopoDS::Edge(ex.Current());
      const EdgeUse use{edge, face};
      if (!bs.IsNull()) {
        Candidate& c = surfaces[surface_index.at(bs.get())];
        c.p.uses.push_back(use);
      }
    }
  }

  // Edges: every edge TShape once; its curve by handle; its uses in every face.
  std::map<const TopoDS_TShape*, std::vector<EdgeUse>> uses_of_edge;
  for (Candidate& c : surfaces)
    for (const EdgeUse& u : c.p.uses) uses_of_edge[u.edge.TShape().get()].push_back(u);
  // Edges on non-B-spline faces matter for curve slots too (their pcurves follow the curve).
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
  // Deduplicate uses (a seam appears twice in its face).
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
  for (Candidate& c : surfaces) {
    std::vector<EdgeUse> unique;
    for (const EdgeUse& u : c.p.uses) {
      bool dup = std::any_of(unique.begin(), unique.end(), [&](const EdgeUse& o) {
        return o.face.IsSame(u.face) && o.edge.IsSame(u.edge);
      });
      if (!dup) unique.push_back(u);
    }
    c.p.uses = std::move(unique);
  }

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
      sv.skipped.push_back({"degenerate edge", SkipReason::degenerate_edge});
      continue;
    }
    TopLoc_Location loc;
    double f = 0, l = 0;
    const Handle(Geom_Curve) stored = BRep_Tool::Curve(edge, loc, f, l);
    if (stored.IsNull()) {
      sv.skipped.push_back({"edge without 3D curve", SkipReason::degenerate_edge});
      continue;
    }
    const Handle(Geom_Curve) basis = unwrap(stored);
    auto bc = Handle(Geom_BSplineCurve)::DownCast(basis);
    if (bc.IsNull()) {
      if (curve_index.emplace(basis.get(), curves.size()).second) {
        sv.skipped.push_back({std::string("curve (") + basis->DynamicType()->Name() + ")", SkipReason::not_bspline});
        curves.emplace_back();
        curves.back().problem[0] = SkipReason::not_bspline;
      }
      continue;
    }
    auto [it, fresh] = curve_index.emplace(bc.get(), curves.size());
    if (fresh) {
      Candidate c;
      c.p.kind = PrimitiveKind::curve;
      c.p.curve = bc;
      c.problem[0] = curve_problem(*bc);
      curves.push_back(std::move(c));
    }
    Candidate& c = curves[it->second];
    c.p.edges.push_back(edge);
    edge_of_tshape[ts] = it->second;
    if (uit != uses_of_edge.end())
      for (const EdgeUse& u : uit->second) c.p.uses.push_back(u);
  }

  // 2. Pcurve conditions: a surface's pcurves must have exact images of degree 2q ≤ 25; a curve's
  // pcurves must have an exact B-spline form on the same parameter.
  for (Candidate& c : surfaces) {
    if (c.p.surface.IsNull() || (c.problem[0] && c.problem[1])) continue;
    std::optional<SkipReason> pc;
    for (const EdgeUse& u : c.p.uses) {
      for (const auto& p : stored_pcurves(u))
        if (auto r = pcurve_problem(p, true)) { pc = r; break; }
      if (pc) break;
    }
    if (pc) {
      for (auto& pr : c.problem)
        if (!pr) pr = pc;
    }
  }
  // The costly parts, independent of each other and only reading the shape, run side by side:
  // the model's area centre (BRepGProp over every face), each face's area and centre (its order
  // key) and each curve's same-parameter and crossing tests, every result in its own place.
  auto curve_check = [](Candidate& c) {
    for (const EdgeUse& u : c.p.uses) {
      const auto stored = stored_pcurves(u);
      for (const auto& p : stored)
        if (auto r = pcurve_problem(p, false)) { c.problem[0] = r; break; }
      if (c.problem[0]) break;
      // A plane keeps no pcurve: BRep_Tool projects the 3D curve on demand, and BRepCheck samples
      // that projection, so a 3D curve that leaves the plane beyond the tolerance is the same
      // defect (voron2__blower_fan_duct_volcano: 2.27e-4 against a tolerance of 2.265e-4).
      if ((!stored[0].IsNull() || on_plane(u.face)) && !truly_same_parameter(u)) {
        c.problem[0] = SkipReason::edge_not_same_parameter;
        break;
      }
      if (crosses_its_wire(u)) {
        c.problem[0] = SkipReason::crossing_wire;
        break;
      }
    }
  };
  std::vector<Candidate*> to_check;
  for (Candidate& c : curves)
    if (!c.p.curve.IsNull() && !c.problem[0]) to_check.push_back(&c);
  GProp_GProps whole;
  const int nf = faces.Extent();
  std::vector<FaceMeasure> measures(static_cast<std::size_t>(nf));
  // Two groups, each on one thread: the curve tests, and the surface integrals. Not one queue of
  // small tasks: BRepLib_CheckCurveOnSurface's target function opens an OCCT error handler per
  // evaluation, and OCCT 7.6 keeps those on one mutex-guarded list, so two threads in curve tests
  // at once wait on each other (perf on cornetta: a fifth of the samples in that lock, +45 % CPU,
  // no gain in wall time).
  run_parallel(2, [&](std::size_t group) {
    if (group == 0) {
      for (Candidate* c : to_check) curve_check(*c);
      return;
    }
    BRepGProp::SurfaceProperties(shape, whole);
    for (std::size_t f = 0; f < measures.size(); ++f) measures[f] = face_measure(TopoDS::Face(faces(int(f) + 1)));
  });
  const gp_Pnt centre = whole.Mass() > 0 ? whole.CentreOfMass() : gp_Pnt();
  // The largest offset of the code must be reachable from the reference knot.
  const double largest_offset = code.max_rel + code.bin_width();
  auto reachable = [&](const KnotVector& k) {
    // A reference knot nearer an end than the largest offset needs a map whose end derivatives
    // differ by orders of magnitude: exact in theory, but the pcurve images lose every digit
    // (occt__trj4_pm2-ec-214: a near-double knot 1e-6 from the end, a line pcurve image off by
    // 173 mm). The offsets are relative to the domain, so is this distance.
    const Interval d = k.domain();
    const double r = (reference_parameter(k) - d.lo) / d.length();
    if (!(r >= largest_offset && 1.0 - r >= largest_offset)) return false;
    return bool(MobiusMap::with_offset(k.domain(), reference_parameter(k), largest_offset));
  };
  for (Candidate& c : surfaces) {
    if (c.p.surface.IsNull()) continue;
    if (!c.problem[0] && !reachable(u_knots(*c.p.surface))) c.problem[0] = SkipReason::reference_near_end;
    if (!c.problem[1] && !reachable(v_knots(*c.p.surface))) c.problem[1] = SkipReason::reference_near_end;
  }
  for (Candidate& c : curves)
    if (!c.p.curve.IsNull() && !c.problem[0] && !reachable(knots_of(*c.p.curve)))
      c.problem[0] = SkipReason::reference_near_end;

  // Identical nets at the same place cannot be told apart by extraction: none of them is a slot.
  {
    std::map<std::pair<Fingerprint, std::array<std::int64_t, 3>>, std::vector<Candidate*>> groups;
    const double aq = key_size * order_quantum_rel;
    auto add = [&](Candidate& c, const NetPrint& np, const std::vector<TopoDS_Shape>& owners) {
      const auto a = anchor_of(owners);
      groups[{np.fingerprint, {q(a[0], aq), q(a[1], aq), q(a[2], aq)}}].push_back(&c);
    };
    for (Candidate& c : surfaces)
      if (!c.p.surface.IsNull() && !(c.problem[0] && c.problem[1]))
        add(c, print_surface(*c.p.surface, size), std::vector<TopoDS_Shape>(c.p.faces.begin(), c.p.faces.end()));
    for (Candidate& c : curves)
      if (!c.p.curve.IsNull() && !c.problem[0])
        add(c, print_curve(*c.p.curve, size), std::vector<TopoDS_Shape>(c.p.edges.begin(), c.p.edges.end()));
    for (auto& [key, members] : groups)
      if (members.size() > 1)
        for (Candidate* c : members)
          for (auto& pr : c->problem)
            if (!pr) pr = SkipReason::duplicate_net;
  }

  for (std::size_t i = 0; i < surfaces.size(); ++i) {
    Candidate& c = surfaces[i];
    if (c.p.surface.IsNull()) continue;
    for (int d = 0; d < 2; ++d)
      if (c.problem[d])
        sv.skipped.push_back({"surface " + std::to_string(i) + (d == 0 ? " (u)" : " (v)"), *c.problem[d]});
  }
  for (std::size_t i = 0; i < curves.size(); ++i) {
    Candidate& c = curves[i];
    if (!c.p.curve.IsNull() && c.problem[0])
      sv.skipped.push_back({"curve " + std::to_string(i), *c.problem[0]});
  }

  // 3. Order: depth-first forest over located faces (docs/brep.md).
  std::vector<Key> fkeys(static_cast<std::size_t>(nf));
  for (int i = 0; i < nf; ++i) fkeys[std::size_t(i)] = face_key(measures[std::size_t(i)], centre, key_size);
  std::vector<int> rank(static_cast<std::size_t>(nf));
  {
    std::vector<int> order = sorted_by(fkeys);
    for (int r = 0; r < nf; ++r) rank[std::size_t(order[std::size_t(r)])] = r;
  }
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

  std::vector<int> primitive_of_surface(surfaces.size(), -1), primitive_of_curve(curves.size(), -1);
  auto add_surface_slots = [&](std::size_t si) {
    Candidate& c = surfaces[si];
    if (c.p.surface.IsNull() || primitive_of_surface[si] >= 0 || (c.problem[0] && c.problem[1])) return;
    primitive_of_surface[si] = int(model.primitives.size());
    const std::size_t index = model.primitives.size();
    model.primitives.push_back(c.p);
    if (!c.problem[0]) { sv.record.slots.push_back({SlotKind::surface_u, index}); ++sv.surface_slots; }
    if (!c.problem[1]) { sv.record.slots.push_back({SlotKind::surface_v, index}); ++sv.surface_slots; }
  };
  auto add_curve_slot = [&](std::size_t ci) {
    Candidate& c = curves[ci];
    if (c.p.curve.IsNull() || primitive_of_curve[ci] >= 0 || c.problem[0]) return;
    primitive_of_curve[ci] = int(model.primitives.size());
    sv.record.slots.push_back({SlotKind::curve, model.primitives.size()});
    ++sv.curve_slots;
    model.primitives.push_back(c.p);
  };
  auto edges_in_order = [&](const TopoDS_Shape& s) {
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
  };
  auto visit = [&](int fi) {
    const TopoDS_Face face = TopoDS::Face(faces(fi + 1));
    TopLoc_Location loc;
    const Handle(Geom_Surface) stored = BRep_Tool::Surface(face, loc);
    if (!stored.IsNull()) {
      auto it = surface_index.find(unwrap(stored).get());
      if (it != surface_index.end()) add_surface_slots(it->second);
    }
    for (const TopoDS_Edge& e : edges_in_order(face)) {
      auto it = edge_of_tshape.find(e.TShape().get());
      if (it != edge_of_tshape.end()) add_curve_slot(it->second);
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
  for (const TopoDS_Edge& e : edges_in_order(shape)) {
    auto it = edge_of_tshape.find(e.TShape().get());
    if (it != edge_of_tshape.end()) add_curve_slot(it->second);
  }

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
