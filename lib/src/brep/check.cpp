// The exactness figures of a mark: validity, deviations, area and volume (docs/brep.md, "Checks").
#include <BRepCheck.hxx>
#include <BRepCheck_Analyzer.hxx>
#include <BRepCheck_ListOfStatus.hxx>
#include <BRepCheck_Result.hxx>
#include <TopAbs.hxx>
#include <BRepGProp_Domain.hxx>
#include <BRepGProp_Face.hxx>
#include <BRepGProp_Sinert.hxx>
#include <BRepGProp_Vinert.hxx>
#include <BRep_Builder.hxx>
#include <BinTools_Curve2dSet.hxx>
#include <BinTools_CurveSet.hxx>
#include <BinTools_OStream.hxx>
#include <BinTools_SurfaceSet.hxx>
#include <TopExp_Explorer.hxx>
#include <TopoDS_Compound.hxx>
#include <TopoDS_Iterator.hxx>
#include <BRep_Tool.hxx>
#include <GProp_GProps.hxx>
#include <GeomAPI_ProjectPointOnCurve.hxx>
#include <GeomAPI_ProjectPointOnSurf.hxx>
#include <TopExp.hxx>
#include <TopTools_IndexedMapOfShape.hxx>
#include <Geom2d_Curve.hxx>
#include <TopoDS.hxx>
#include <TopoDS_Edge.hxx>
#include <TopoDS_Face.hxx>

#include <algorithm>
#include <map>
#include <optional>
#include <utility>
#include <cmath>
#include <span>
#include <sstream>
#include <functional>
#include <future>

#include "brep/embed_model.h"
#include "brep/model.h"
#include "brep/occt_guard.h"
#include "brep/parallel.h"
#include "brep/quadrature.h"
#include "brep/refine_pcurves.h"

namespace knotmark {
namespace {

/// Largest point deviation accepted after a mark: far below OCCT's Precision::Confusion()
/// (1e-7), far above double rounding (1e-15 × model size).
constexpr double shape_tolerance_rel = 1e-12;
/// Area and volume must agree to this relative precision, which the adaptive integrators reach.
constexpr double property_tolerance_rel = 1e-10;
/// The adaptive BRepGProp integrators' requested relative error: OCCT's default Gauss order
/// drifts by 1e-4 on reparameterized faces and would hide real errors.
constexpr double gprop_eps = 1e-10;
/// Samples per direction for the evaluation check, and for the projection check.
constexpr int eval_samples = 9;
constexpr int projection_samples = 5;


/// Finer requests to the same integrator for the faces whose cover and stego integrals disagree
/// beyond the bound (1e-14: about where the integrator's own rounding takes over).
constexpr double refinement_eps[] = {1e-12, 1e-13, 1e-14};

// Area and volume, face by face. BRepGProp::SurfaceProperties / VolumeProperties (OCCT 7.6,
// BRepGProp.cxx surfaceProperties / volumeProperties) are a loop over TopExp_Explorer(S, FACE)
// that integrates each face on its own (BRepGProp_Face + BRepGProp_Domain + BRepGProp_Sinert /
// BRepGProp_Vinert at one location point and the requested eps) and adds the results
// (GProp_GProps::Add); a face's integral depends on nothing but its surface, its location and
// orientation, its edges' pcurves on it (for a plane: the 3D curve they are computed from),
// their ranges, the location point and eps. So a face whose data are bit-identical in cover and
// stego (face_signature below) contributes bit-identical integrals to both sums: the drift of
// the totals is exactly the drift summed over the other faces, and only those are integrated
// at the check's precision. The volume of each face is taken relative to one point, the same for
// both shapes, so that the per-face volumes compare (the total does not depend on the point).

using brep::FaceIntegrals;
/// One BRepGProp integrator (Sinert: area, Vinert: volume) over a face: adaptive below eps 1,
/// else OCCT's fixed Gauss order; over the face's wires unless it has none (natural bounds).
template <class Integrator>
double mass_of(const TopoDS_Face& f, BRepGProp_Face& bf, const gp_Pnt& origin, double eps) {
  BRepGProp_Domain bd;
  const bool natural = f.NbChildren() == 0;
  if (!natural) bd.Init(f);
  Integrator g;
  g.SetLocation(origin);
  if (eps < 1.0) g.Perform(bf, bd, eps);
  else if (natural) g.Perform(bf);
  else g.Perform(bf, bd);
  return g.Mass();
}

/// The adaptive requests (eps < 1) integrate a copy of the face whose pcurves have knots where
/// they cross the surface's knot lines (refine_pcurves.h): BRepGProp cuts its boundary integral
/// only at pcurve knots and can miss the kink of a crossing (1.4e-8 of the face on
/// occt__trj3_s1-id-203, 4e-13 refined). The fixed order (the totals) integrates the face as is.
FaceIntegrals integrate(const TopoDS_Face& face, const gp_Pnt& origin, double eps, bool with_volume) {
  FaceIntegrals out;
  TopLoc_Location loc;
  if (BRep_Tool::Surface(face, loc).IsNull()) return out;  // as BRepGProp: no surface, no contribution
  const TopoDS_Face f = eps < 1.0 ? brep::knot_line_refined(face) : face;
  BRepGProp_Face bf(f);
  out.area = mass_of<BRepGProp_Sinert>(f, bf, origin, eps);
  const TopAbs_Orientation o = f.Orientation();
  if (with_volume && (o == TopAbs_FORWARD || o == TopAbs_REVERSED))
    out.volume = mass_of<BRepGProp_Vinert>(f, bf, origin, eps);
  return out;
}

/// Every datum of a face occurrence that its integrals and its BRepCheck verdict (face, wires,
/// edges and vertices in its context) read, as bytes (BinTools writes every double as it is):
/// equal signatures mean bit-identical inputs.
std::string face_signature(const TopoDS_Face& f) {
  std::ostringstream bytes(std::ios::out | std::ios::binary);
  BinTools_OStream os(bytes);
  auto put_trsf = [&](const TopLoc_Location& l) { os << l.Transformation(); };
  os << int(f.Orientation());
  put_trsf(f.Location());
  os << BRep_Tool::Tolerance(f) << BRep_Tool::NaturalRestriction(f);
  TopLoc_Location sloc;
  const Handle(Geom_Surface)& surface = BRep_Tool::Surface(f, sloc);
  if (!surface.IsNull()) BinTools_SurfaceSet::WriteSurface(surface, os);
  put_trsf(sloc);
  for (TopoDS_Iterator w(f); w.More(); w.Next()) {
    os << int(w.Value().Orientation()) << int(w.Value().ShapeType());
    if (w.Value().ShapeType() != TopAbs_WIRE) continue;
    for (TopoDS_Iterator it(w.Value()); it.More(); it.Next()) {
      if (it.Value().ShapeType() != TopAbs_EDGE) continue;
      const TopoDS_Edge e = TopoDS::Edge(it.Value());
      os << int(e.Orientation()) << BRep_Tool::Tolerance(e) << BRep_Tool::Degenerated(e)
         << BRep_Tool::SameParameter(e) << BRep_Tool::SameRange(e);
      put_trsf(e.Location());
      TopLoc_Location cloc;
      double c0 = 0, c1 = 0;
      const Handle(Geom_Curve) curve = BRep_Tool::Curve(e, cloc, c0, c1);
      if (!curve.IsNull()) BinTools_CurveSet::WriteCurve(curve, os);
      put_trsf(cloc);
      os << c0 << c1;
      // Both sides of a seam; on a plane the pcurve is computed from the 3D curve, as the
      // integrator and BRepCheck get it.
      for (TopAbs_Orientation side : {TopAbs_FORWARD, TopAbs_REVERSED}) {
        double p0 = 0, p1 = 0;
        const Handle(Geom2d_Curve) pc = BRep_Tool::CurveOnSurface(TopoDS::Edge(e.Oriented(side)), f, p0, p1);
        if (!pc.IsNull()) BinTools_Curve2dSet::WriteCurve2d(pc, os);
        os << p0 << p1;
      }
      for (TopoDS_Iterator vi(e); vi.More(); vi.Next()) {
        const TopoDS_Vertex v = TopoDS::Vertex(vi.Value());
        os << int(v.Orientation()) << BRep_Tool::Pnt(v) << BRep_Tool::Tolerance(v);
        try {
          os << BRep_Tool::Parameter(v, e) << BRep_Tool::Parameter(v, e, f);
        } catch (const Standard_Failure&) {
          os << int(-1);  // no parameter representation: the same on both sides if unchanged
        }
      }
    }
  }
  return bytes.str();
}

std::vector<double> samples_in(Interval d, int n) {
  std::vector<double> out;
  for (int i = 0; i < n; ++i) out.push_back(d.lo + d.length() * (double(i) + 0.5) / double(n));
  return out;
}

/// Newton steps that polish a projection: Extrema stops at a parametric tolerance of ~1e-9, which
/// leaves distances of 1e-10 × model size where the true distance is at rounding level.
constexpr int projection_newton_steps = 8;

/// The distance from p to s after Gauss-Newton steps on |S(u, v) − p|² from (u, v), inside the bounds.
double refine_on_surface(const Geom_BSplineSurface& s, const gp_Pnt& p, double u, double v) {
  double ulo, uhi, vlo, vhi;
  s.Bounds(ulo, uhi, vlo, vhi);
  double best = s.Value(u, v).Distance(p);
  for (int k = 0; k < projection_newton_steps; ++k) {
    gp_Pnt q;
    gp_Vec su, sv;
    s.D1(u, v, q, su, sv);
    const gp_Vec r(p, q);
    const double a = su.Dot(su), b = su.Dot(sv), c = sv.Dot(sv), det = a * c - b * b;
    if (!(std::abs(det) > 0)) break;
    const double ru = r.Dot(su), rv = r.Dot(sv);
    u = std::clamp(u - (c * ru - b * rv) / det, ulo, uhi);
    v = std::clamp(v - (a * rv - b * ru) / det, vlo, vhi);
    best = std::min(best, s.Value(u, v).Distance(p));
  }
  return best;
}

double refine_on_curve(const Geom_BSplineCurve& c, const gp_Pnt& p, double t) {
  double best = c.Value(t).Distance(p);
  for (int k = 0; k < projection_newton_steps; ++k) {
    gp_Pnt q;
    gp_Vec d;
    c.D1(t, q, d);
    const double dd = d.Dot(d);
    if (!(dd > 0)) break;
    t = std::clamp(t - gp_Vec(p, q).Dot(d) / dd, c.FirstParameter(), c.LastParameter());
    best = std::min(best, c.Value(t).Distance(p));
  }
  return best;
}

/// The parameter of the foot of p on c after Newton steps from t (within [lo, hi]): Extrema's
/// parametric tolerance alone moved the boundary figure's stego point by up to 6e-10 × model size.
double polish_on_curve(const Geom_Curve& c, const gp_Pnt& p, double t, double lo, double hi) {
  double best_t = t, best = c.Value(t).Distance(p);
  for (int k = 0; k < projection_newton_steps; ++k) {
    gp_Pnt q;
    gp_Vec d1, d2;
    c.D2(t, q, d1, d2);
    const gp_Vec r(p, q);
    const double denom = d1.Dot(d1) + r.Dot(d2);
    if (!(std::abs(denom) > 0)) break;
    t = std::clamp(t - r.Dot(d1) / denom, lo, hi);
    const double dist = c.Value(t).Distance(p);
    if (dist < best) { best = dist; best_t = t; }
  }
  return best_t;
}

/// Samples per pcurve for the boundary check.
constexpr int boundary_samples = 11;

/// Max over corresponding faces and edges (same exploration order) of |S(p(t)) − S'(p'(t'))|.
/// Only the changed faces are passed: on a bit-identical face every term is exactly 0.
double boundary_deviation(const std::vector<TopoDS_Face>& f0, const std::vector<TopoDS_Face>& f1) {
  double worst = 0;
  for (std::size_t i = 0; i < f0.size(); ++i) {
    const TopoDS_Face& a = f0[i];
    const TopoDS_Face& b = f1[i];
    const Handle(Geom_Surface) sa = BRep_Tool::Surface(a), sb = BRep_Tool::Surface(b);
    if (sa.IsNull() || sb.IsNull()) continue;
    TopTools_IndexedMapOfShape ea, eb;
    TopExp::MapShapes(a, TopAbs_EDGE, ea);
    TopExp::MapShapes(b, TopAbs_EDGE, eb);
    if (ea.Extent() != eb.Extent()) return std::numeric_limits<double>::infinity();
    for (int k = 1; k <= ea.Extent(); ++k) {
      const TopoDS_Edge xa = TopoDS::Edge(ea(k)), xb = TopoDS::Edge(eb(k));
      double fa = 0, la = 0, fb = 0, lb = 0, ca0 = 0, ca1 = 0, cb0 = 0, cb1 = 0;
      const Handle(Geom2d_Curve) pa = BRep_Tool::CurveOnSurface(xa, a, fa, la);
      const Handle(Geom2d_Curve) pb = BRep_Tool::CurveOnSurface(xb, b, fb, lb);
      if (pa.IsNull() || pb.IsNull()) continue;
      const Handle(Geom_Curve) ca = BRep_Tool::Curve(xa, ca0, ca1), cb = BRep_Tool::Curve(xb, cb0, cb1);
      // One projector per edge (its Extrema set-up is built once), only if some sample needs it.
      std::optional<GeomAPI_ProjectPointOnCurve> projector;
      for (int j = 0; j < boundary_samples; ++j) {
        const double t = fa + (la - fa) * double(j) / double(boundary_samples - 1);
        // The stego parameter of the same edge point: by projection on the stego's 3D curve (a
        // curve map changes it), else by the ranges (degenerate edges).
        double tb = fb + (lb - fb) * double(j) / double(boundary_samples - 1);
        if (!ca.IsNull() && !cb.IsNull()) {
          const gp_Pnt target = ca->Value(t);
          // An edge whose curve the mark left alone evaluates to the same point at the same
          // parameter; projecting would only add Extrema's error (and on a curve that nearly
          // doubles back, find the other branch).
          if (cb->Value(t).Distance(target) == 0.0) {
            tb = t;
          } else {
            if (!projector) projector.emplace().Init(cb, cb0, cb1);
            projector->Perform(target);
            if (projector->NbPoints() > 0)
              tb = polish_on_curve(*cb, target, projector->LowerDistanceParameter(), cb0, cb1);
          }
        }
        const gp_Pnt2d qa = pa->Value(t), qb = pb->Value(tb);
        worst = std::max(worst, sa->Value(qa.X(), qa.Y()).Distance(sb->Value(qb.X(), qb.Y())));
      }
    }
  }
  return worst;
}

/// How many failing sub-shapes invalidity() names before it only counts.
constexpr int invalidity_examples = 4;

/// The BRepCheck statuses of an invalid shape: each failing sub-shape (its type and index in
/// TopExp::MapShapes order) with its own statuses and those in the context of another sub-shape
/// (e.g. an edge's pcurve on a face), so that a failure names its cause.
std::string invalidity(const BRepCheck_Analyzer& analyzer, const TopoDS_Shape& shape) {
  std::ostringstream os;
  int failing = 0;
  auto statuses = [](const BRepCheck_ListOfStatus& list) {
    std::ostringstream s;
    for (BRepCheck_ListOfStatus::Iterator it(list); it.More(); it.Next())
      if (it.Value() != BRepCheck_NoError) BRepCheck::Print(it.Value(), s);
    std::string out = s.str();
    std::replace(out.begin(), out.end(), '\n', ' ');
    return out;
  };
  for (TopAbs_ShapeEnum type : {TopAbs_VERTEX, TopAbs_EDGE, TopAbs_WIRE, TopAbs_FACE, TopAbs_SHELL, TopAbs_SOLID}) {
    TopTools_IndexedMapOfShape subs;
    TopExp::MapShapes(shape, type, subs);
    for (int i = 1; i <= subs.Extent(); ++i) {
      Handle(BRepCheck_Result) res;
      try {
        res = analyzer.Result(subs(i));
      } catch (const Standard_Failure&) {
        continue;  // not analysed (the analyzer keeps only what it visited)
      }
      if (res.IsNull()) continue;
      std::string own = statuses(res->Status()), context;
      for (res->InitContextIterator(); res->MoreShapeInContext(); res->NextShapeInContext()) {
        const std::string st = statuses(res->StatusOnShape());
        if (!st.empty()) context += st + "(in " + TopAbs::ShapeTypeToString(res->ContextualShape().ShapeType()) + ") ";
      }
      if (own.empty() && context.empty()) continue;
      if (++failing <= invalidity_examples)
        os << TopAbs::ShapeTypeToString(type) << " " << i << ": " << own << context << "; ";
    }
  }
  if (failing > invalidity_examples) os << "... " << failing << " failing sub-shapes";
  return os.str();
}

/// The BRepCheck statuses that `analyzer` found on `face` or on its wires, edges and vertices
/// (their own, and those in the context of this face); empty when there are none.
std::string face_failures(const BRepCheck_Analyzer& analyzer, const TopoDS_Face& face) {
  std::ostringstream os;
  auto add = [&](const BRepCheck_ListOfStatus& list) {
    for (BRepCheck_ListOfStatus::Iterator it(list); it.More(); it.Next())
      if (it.Value() != BRepCheck_NoError) BRepCheck::Print(it.Value(), os);
  };
  auto visit = [&](const TopoDS_Shape& sub) {
    Handle(BRepCheck_Result) res;
    try {
      res = analyzer.Result(sub);
    } catch (const Standard_Failure&) {
      return;  // not analysed
    }
    if (res.IsNull()) return;
    add(res->Status());
    for (res->InitContextIterator(); res->MoreShapeInContext(); res->NextShapeInContext())
      if (sub.IsSame(face) || res->ContextualShape().IsSame(face)) add(res->StatusOnShape());
  };
  visit(face);
  for (TopAbs_ShapeEnum type : {TopAbs_WIRE, TopAbs_EDGE, TopAbs_VERTEX}) {
    TopTools_IndexedMapOfShape subs;
    TopExp::MapShapes(face, type, subs);
    for (int i = 1; i <= subs.Extent(); ++i) visit(subs(i));
  }
  std::string out = os.str();
  std::replace(out.begin(), out.end(), '\n', ' ');
  while (!out.empty() && out.back() == ' ') out.pop_back();
  return out;
}

std::function<bool(int)>& check_fault() {
  static std::function<bool(int)> fault;
  return fault;
}

}  // namespace

void brep::set_check_fault_for_testing(std::function<bool(int face)> fault) { check_fault() = std::move(fault); }

const char* to_string(AreaIntegrator integrator) noexcept {
  switch (integrator) {
    case AreaIntegrator::adaptive: return "adaptive";
    case AreaIntegrator::paired: return "paired";
  }
  return "?";
}

bool MarkCheck::passed() const noexcept {
  return geometry_passed() && area_drift_rel <= property_tolerance_rel && volume_drift_rel <= property_tolerance_rel;
}

bool MarkCheck::geometry_passed() const noexcept {
  return (!valid_before || valid_after) && faces_before == faces_after && edges_before == edges_after &&
         vertices_before == vertices_after && max_tolerance_raise <= 0 && max_eval_deviation_rel <= shape_tolerance_rel &&
         max_projection_deviation_rel <= shape_tolerance_rel && max_boundary_deviation_rel <= shape_tolerance_rel &&
         primitives_unmatched == 0;
}

std::string MarkCheck::summary() const {
  std::ostringstream os;
  os << "valid " << valid_before << "->" << valid_after << ", faces " << faces_before << "->" << faces_after
     << ", edges " << edges_before << "->" << edges_after << ", vertices " << vertices_before << "->"
     << vertices_after << ", tolerance raise " << max_tolerance_raise << ", area drift " << area_drift_rel
     << " (noise " << area_noise_rel << "), volume drift " << volume_drift_rel << " (noise " << volume_noise_rel << ")" << ", eval dev " << max_eval_deviation_rel << ", proj dev "
     << max_projection_deviation_rel << ", boundary dev " << max_boundary_deviation_rel << ", primitives " << primitives_compared << " (unmatched "
     << primitives_unmatched << "), faces compared " << faces_compared;
  os << ", integrator " << to_string(integrator) << " (" << faces_paired << " faces paired)";
  if (finest_eps < 1e-10) os << ", integrated down to eps " << finest_eps << " where cover and stego disagreed";
  if (!invalid_after.empty()) os << ", invalid after: " << invalid_after;
  return os.str();
}

namespace {

/// The cover's own handles for the primitives of `marked` (a model of the stego, whose handles
/// the mark changed in place), found through the sub-shape at the same exploration index of the
/// cover (a deep copy explores in the same order).
std::vector<brep::Primitive> cover_primitives(const brep::Model& marked, const TopTools_IndexedMapOfShape& f0,
                                              const TopTools_IndexedMapOfShape& f1, const TopTools_IndexedMapOfShape& e0,
                                              const TopTools_IndexedMapOfShape& e1) {
  std::map<const TopoDS_TShape*, int> face_index, edge_index;
  for (int i = f1.Extent(); i >= 1; --i) face_index[f1(i).TShape().get()] = i;
  for (int i = e1.Extent(); i >= 1; --i) edge_index[e1(i).TShape().get()] = i;
  std::vector<brep::Primitive> out;
  for (const brep::Primitive& p : marked.primitives) {
    brep::Primitive q;
    q.kind = p.kind;
    if (p.kind == PrimitiveKind::surface && !p.faces.empty()) {
      if (auto it = face_index.find(p.faces.front().TShape().get()); it != face_index.end()) {
        TopLoc_Location loc;  // the handle itself: with a location, Surface(F) returns a moved copy
        q.surface = Handle(Geom_BSplineSurface)::DownCast(brep::unwrap(BRep_Tool::Surface(TopoDS::Face(f0(it->second)), loc)));
      }
    } else if (p.kind == PrimitiveKind::curve && !p.edges.empty()) {
      if (auto it = edge_index.find(p.edges.front().TShape().get()); it != edge_index.end()) {
        double a = 0, b = 0;
        TopLoc_Location loc;
        q.curve = Handle(Geom_BSplineCurve)::DownCast(brep::unwrap(BRep_Tool::Curve(TopoDS::Edge(e0(it->second)), loc, a, b)));
      }
    }
    out.push_back(std::move(q));
  }
  return out;
}

/// The maps of each marked surface of `marked` (a model of the stego), by its stego handle, from
/// the maps embed applied (parallel to the record's slots); surfaces without a slot are absent.
std::map<const Standard_Transient*, brep::SurfaceMaps> surface_maps(const brep::Model& marked,
                                                                     std::span<const MobiusMap> maps) {
  std::map<const Standard_Transient*, brep::SurfaceMaps> out;
  const CoverRecord& record = marked.survey.record;
  for (std::size_t k = 0; k < record.slots.size() && k < maps.size(); ++k) {
    const SlotRecord& slot = record.slots[k];
    if (slot.kind == SlotKind::curve) continue;
    const brep::Primitive& p = marked.primitives[slot.primitive];
    if (p.surface.IsNull()) continue;
    brep::SurfaceMaps& m = out[p.surface.get()];
    (slot.kind == SlotKind::surface_v ? m.v : m.u) = maps[k];
  }
  return out;
}

/// How check_marked_model integrates (nullptr in check: adaptive).
struct PairedRule {
  std::span<const MobiusMap> maps;
};

/// The cover and stego as the check compares them: their sub-shapes by index (TopExp::MapShapes),
/// their face occurrences in BRepGProp's order, and which occurrence pairs changed.
struct Compared {
  TopTools_IndexedMapOfShape f0, f1, e0, e1, v0, v1;
  std::vector<TopoDS_Face> o0, o1;
  bool corresponds = false;   ///< same counts: a copy explores in the same order
  std::vector<bool> changed;  ///< per occurrence pair; all true when they do not correspond
  std::vector<TopoDS_Face> changed0, changed1;
};

/// Where the faces that fail a figure are blamed: check_marked_model's `blame`, when the
/// topologies correspond (else nothing is attributed); the primitives of faces are found once,
/// on the first failure, so that a passing check costs nothing more.
struct Attribution {
  std::vector<brep::FaceBlame>* blame = nullptr;
  const brep::Model* marked = nullptr;
  std::optional<brep::PrimitivesOfFaces> primitives_of;
  [[nodiscard]] bool wanted() const { return blame != nullptr; }
  void add(brep::FaceBlame::Kind kind, int face, std::string why, const TopoDS_Shape& changed_face) {
    if (!primitives_of) primitives_of.emplace(*marked);
    blame->push_back({kind, face, std::move(why), (*primitives_of)(changed_face)});
  }
};

/// Counts of faces, edges and vertices, the largest edge tolerance raise, and the face pairing.
Compared compare_topology(const TopoDS_Shape& cover, const TopoDS_Shape& stego, MarkCheck& c) {
  Compared compared;
  auto& [f0, f1, e0, e1, v0, v1, o0, o1, corresponds, changed, changed0, changed1] = compared;
  TopExp::MapShapes(cover, TopAbs_FACE, f0);
  TopExp::MapShapes(stego, TopAbs_FACE, f1);
  TopExp::MapShapes(cover, TopAbs_EDGE, e0);
  TopExp::MapShapes(stego, TopAbs_EDGE, e1);
  TopExp::MapShapes(cover, TopAbs_VERTEX, v0);
  TopExp::MapShapes(stego, TopAbs_VERTEX, v1);
  c.faces_before = std::size_t(f0.Extent());
  c.faces_after = std::size_t(f1.Extent());
  c.edges_before = std::size_t(e0.Extent());
  c.edges_after = std::size_t(e1.Extent());
  c.vertices_before = std::size_t(v0.Extent());
  c.vertices_after = std::size_t(v1.Extent());
  // Edge tolerances edge by edge when the topology corresponds (a copy explores in the same
  // order), else the largest tolerance of each.
  c.max_tolerance_raise = -std::numeric_limits<double>::infinity();
  if (e0.Extent() == e1.Extent()) {
    for (int i = 1; i <= e0.Extent(); ++i)
      c.max_tolerance_raise = std::max(c.max_tolerance_raise, BRep_Tool::Tolerance(TopoDS::Edge(e1(i))) -
                                                                  BRep_Tool::Tolerance(TopoDS::Edge(e0(i))));
  } else {
    double t0 = 0, t1 = 0;
    for (int i = 1; i <= e0.Extent(); ++i) t0 = std::max(t0, BRep_Tool::Tolerance(TopoDS::Edge(e0(i))));
    for (int i = 1; i <= e1.Extent(); ++i) t1 = std::max(t1, BRep_Tool::Tolerance(TopoDS::Edge(e1(i))));
    c.max_tolerance_raise = t1 - t0;
  }
  if (e0.Extent() == 0) c.max_tolerance_raise = 0;
  // The face occurrences in BRepGProp's order, paired when the topologies correspond; a pair
  // is changed unless both signatures are equal (all faces are, when they do not correspond).
  for (TopExp_Explorer x(cover, TopAbs_FACE); x.More(); x.Next()) o0.push_back(TopoDS::Face(x.Current()));
  for (TopExp_Explorer x(stego, TopAbs_FACE); x.More(); x.Next()) o1.push_back(TopoDS::Face(x.Current()));
  corresponds = o0.size() == o1.size() && f0.Extent() == f1.Extent() && e0.Extent() == e1.Extent() &&
                v0.Extent() == v1.Extent();
  changed.assign(o0.size(), true);
  if (corresponds)
    for (std::size_t i = 0; i < o0.size(); ++i) changed[i] = face_signature(o0[i]) != face_signature(o1[i]);
  if (corresponds)
    for (std::size_t i = 0; i < o0.size(); ++i)
      if (changed[i]) { changed0.push_back(o0[i]); changed1.push_back(o1[i]); }
  c.faces_compared = corresponds ? changed0.size() : o0.size();
  return compared;
}

/// valid_before, valid_after and invalid_after: BRepCheck of the changed faces, or of both shapes
/// when the topologies do not correspond; the invalid faces are blamed.
void check_validity(const TopoDS_Shape& cover, const TopoDS_Shape& stego, const Compared& compared, Attribution& blame_to,
                    MarkCheck& c) {
  const auto& [f0, f1, e0, e1, v0, v1, o0, o1, corresponds, changed, changed0, changed1] = compared;
  // Validity: of the changed faces with their wires, edges and vertices (each in the context of
  // the face), as BRepCheck_Analyzer of the whole shape checks them; the other faces, and the
  // sub-shapes' checks in their context, read bit-identical data. Shells and solids are not
  // re-checked: their checks are topological (connexity, closure, orientation), and the
  // topology is the cover's (the counts above and the pairing).
  auto faces_compound = [](const std::vector<TopoDS_Face>& faces) {
    TopoDS_Compound out;
    BRep_Builder b;
    b.MakeCompound(out);
    for (const TopoDS_Face& f : faces) b.Add(out, f);
    return out;
  };
  const TopoDS_Shape checked0 = corresponds ? TopoDS_Shape(faces_compound(changed0)) : cover;
  const TopoDS_Shape checked1 = corresponds ? TopoDS_Shape(faces_compound(changed1)) : stego;
  // The analyzer keeps a result, with adaptors, for every sub-shape it checked (tens of MB on
  // a large model): it lives only while validity and its attribution need it (this function).
  c.valid_before = BRepCheck_Analyzer(checked0).IsValid();
  const BRepCheck_Analyzer after(checked1);
  c.valid_after = after.IsValid();
  std::vector<bool> faulty(changed1.size(), false);  // by the test hook
  std::string faults;
  if (corresponds && check_fault())
    for (std::size_t k = 0; k < changed1.size(); ++k) {
      const int index = f1.FindIndex(changed1[k]);
      if (!check_fault()(index)) continue;
      faulty[k] = true;
      c.valid_after = false;
      faults += "FACE " + std::to_string(index) + ": test fault; ";
    }
  if (c.valid_before && !c.valid_after) c.invalid_after = faults + invalidity(after, stego);
  if (blame_to.wanted() && c.valid_before && !c.valid_after)
    for (std::size_t k = 0; k < changed1.size(); ++k) {
      const std::string failures = faulty[k] ? std::string("test fault") : face_failures(after, changed1[k]);
      if (failures.empty()) continue;
      const int index = f1.FindIndex(changed1[k]);
      blame_to.add(brep::FaceBlame::Kind::invalid, index,
                   "face " + std::to_string(index) + " invalid when marked (" + failures + ")", changed1[k]);
    }
}


/// Area and volume before and after, their drifts and the noise that can explain them; the faces
/// that carry a drift above the bound are blamed.
void check_properties(const TopoDS_Shape& cover, const Compared& compared, const brep::Model* marked, const PairedRule* paired,
                      Attribution& blame_to, MarkCheck& c) {
  const auto& [f0, f1, e0, e1, v0, v1, o0, o1, corresponds, changed, changed0, changed1] = compared;
  // Area and volume: the totals at OCCT's fixed Gauss order (they are only the denominators),
  // the changed faces by the paired rule where it applies, else adaptively on both sides;
  // unchanged faces cancel exactly.
  TopTools_IndexedMapOfShape solids;
  TopExp::MapShapes(cover, TopAbs_SOLID, solids);
  const bool with_volume = solids.Extent() > 0;
  gp_XYZ centre(0, 0, 0);  // a point near the model, as BRepGProp takes the vertices' mean
  for (int i = 1; i <= v0.Extent(); ++i) centre += BRep_Tool::Pnt(TopoDS::Vertex(v0(i))).XYZ();
  if (v0.Extent() > 0) centre /= double(v0.Extent());
  const gp_Pnt origin(centre);
  auto sum = [&](const std::vector<TopoDS_Face>& faces, double eps) {
    FaceIntegrals t;
    for (const TopoDS_Face& f : faces) {
      const FaceIntegrals x = integrate(f, origin, eps, with_volume);
      t.area += x.area;
      t.volume += x.volume;
    }
    return t;
  };
  // The groups compared: each changed face with its counterpart, or all faces of each side
  // when the topologies do not correspond.
  std::vector<std::vector<TopoDS_Face>> g0, g1;
  if (corresponds) {
    for (std::size_t i = 0; i < changed0.size(); ++i) {
      g0.push_back({changed0[i]});
      g1.push_back({changed1[i]});
    }
  } else {
    g0.push_back(o0);
    g1.push_back(o1);
  }
  // Cover and stego are separate objects (a deep copy: no shared geometry, adaptors or caches),
  // so their integrals run side by side; BRepGProp_Gauss keeps no global state (OCCT 7.6).
  using Integrals = std::vector<FaceIntegrals>;
  auto both = [&](const std::vector<std::size_t>& which, double eps) {
    auto side = [&](const std::vector<std::vector<TopoDS_Face>>& groups) {
      Integrals out;
      for (std::size_t k : which) out.push_back(sum(groups[k], eps));
      return out;
    };
    const brep::Helpers helper(1);  // none when KNOTMARK_THREADS=1 or no core is idle (parallel.h)
    auto stego_side = std::async(helper.count() ? std::launch::async : std::launch::deferred, [&] { return side(g1); });
    Integrals cover_side = side(g0);
    return std::pair{std::move(cover_side), stego_side.get()};
  };
  // The paired rule (check_marked_model): each changed face pair at once, with the maps of its
  // stego surface (identity for a surface without a slot: a face changed by its edges only).
  std::vector<bool> by_rule(g0.size(), false);
  Integrals i0(g0.size()), i1(g0.size());
  if (paired && marked && corresponds) {
    c.integrator = AreaIntegrator::paired;
    const auto maps_of = surface_maps(*marked, paired->maps);
    for (std::size_t k = 0; k < g0.size(); ++k) {
      TopLoc_Location loc;
      const Handle(Geom_Surface) s1 = BRep_Tool::Surface(changed1[k], loc);
      if (s1.IsNull()) continue;
      const auto m = maps_of.find(brep::unwrap(s1).get());
      const brep::SurfaceMaps maps = m == maps_of.end() ? brep::SurfaceMaps{} : m->second;
      const auto x = brep::paired_integrals(changed0[k], changed1[k], maps, origin, with_volume);
      if (!x) continue;
      i0[k] = x->cover;
      i1[k] = x->stego;
      by_rule[k] = true;
      ++c.faces_paired;
    }
  }
  std::vector<std::size_t> adaptive;
  for (std::size_t k = 0; k < g0.size(); ++k)
    if (!by_rule[k]) adaptive.push_back(k);
  {
    auto [a0, a1] = both(adaptive, gprop_eps);
    for (std::size_t j = 0; j < adaptive.size(); ++j) {
      i0[adaptive[j]] = a0[j];
      i1[adaptive[j]] = a1[j];
    }
  }
  // The totals, only denominators: by the paired rule when it took every changed face (their
  // cover sides are at hand) and applies to every other face, else at OCCT's fixed Gauss order
  // (eps ≥ 1), whose error (1e-8–1e-5 on B-spline faces) is nothing to a denominator. Never a
  // mix: OCCT's Vinert and the rule use different per-face forms of the divergence theorem, which
  // only agree summed over a closed shell.
  auto rule_total = [&]() -> std::optional<FaceIntegrals> {
    if (c.faces_paired != g0.size()) return std::nullopt;
    FaceIntegrals t;
    for (std::size_t i = 0, k = 0; i < o0.size(); ++i) {
      std::optional<FaceIntegrals> x;
      if (changed[i]) x = i0[k++];
      else x = brep::face_integrals(o0[i], origin, with_volume);
      if (!x) return std::nullopt;
      t.area += x->area;
      t.volume += x->volume;
    }
    return t;
  };
  std::optional<FaceIntegrals> by_rule_total;
  if (c.integrator == AreaIntegrator::paired) by_rule_total = rule_total();
  const FaceIntegrals total = by_rule_total ? *by_rule_total : sum(o0, 1.0);
  const double area_scale = std::max(std::abs(total.area), 1e-300);
  const double volume_scale = std::max(std::abs(total.volume), 1e-300);
  const Integrals first0 = i0, first1 = i1;
  auto change = [&](double FaceIntegrals::*what) {
    double d = 0;
    for (std::size_t k = 0; k < i0.size(); ++k) d += i1[k].*what - i0[k].*what;
    return d;
  };
  auto drift = [&](double FaceIntegrals::*what, double scale) { return std::abs(change(what)) / scale; };
  auto update_drifts = [&] {
    c.area_drift_rel = drift(&FaceIntegrals::area, area_scale);
    c.volume_drift_rel = with_volume ? drift(&FaceIntegrals::volume, volume_scale) : 0.0;
  };
  update_drifts();
  // A drift above the bound: the groups that carry it (the largest disagreements, until the
  // others sum to at most a tenth of the bound) are integrated again at finer requests, on
  // both sides, until the drift is within the bound. On real trimmed B-spline faces the 1e-10
  // request can settle on a value 3e-7 off that only 1e-14 corrects
  // (soarm100__Wrist_Roll_Pitch_SO101: one face, the cover's side).
  auto carriers = [&](double FaceIntegrals::*what, double scale, std::vector<bool>& pick) {
    std::vector<std::size_t> order(i0.size());
    for (std::size_t k = 0; k < order.size(); ++k) order[k] = k;
    auto gap = [&](std::size_t k) { return std::abs(i1[k].*what - i0[k].*what); };
    std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return gap(a) > gap(b); });
    double rest = 0;
    for (std::size_t k : order) rest += gap(k);
    for (std::size_t k : order) {
      if (rest <= 0.1 * property_tolerance_rel * scale) break;
      pick[k] = true;
      rest -= gap(k);
    }
  };
  // The groups that carry whichever drift is above the bound.
  auto drift_carriers = [&] {
    std::vector<bool> pick(i0.size(), false);
    if (c.area_drift_rel > property_tolerance_rel) carriers(&FaceIntegrals::area, area_scale, pick);
    if (c.volume_drift_rel > property_tolerance_rel) carriers(&FaceIntegrals::volume, volume_scale, pick);
    return pick;
  };
  for (double eps : refinement_eps) {
    if (c.area_drift_rel <= property_tolerance_rel && c.volume_drift_rel <= property_tolerance_rel) break;
    const std::vector<bool> pick = drift_carriers();
    std::vector<std::size_t> which;  // the paired rule has no finer request: its figure stands
    for (std::size_t k = 0; k < pick.size(); ++k)
      if (pick[k] && !by_rule[k]) which.push_back(k);
    if (which.empty()) break;
    auto [r0, r1] = both(which, eps);
    for (std::size_t j = 0; j < which.size(); ++j) {
      i0[which[j]] = r0[j];
      i1[which[j]] = r1[j];
    }
    c.finest_eps = eps;
    update_drifts();
  }
  // The noise that can explain what drift is left: how far the groups that still disagree
  // moved from their 1e-10 integrals to their finest ones, the larger of cover and stego (the
  // integrator can struggle on either side). Groups that agree do not lend theirs.
  // (A group "still disagrees" above bound / (10 n): all below that could not make a tenth of it.)
  const double group_floor = property_tolerance_rel / (10.0 * double(std::max<std::size_t>(g0.size(), 1)));
  auto moved = [&](const Integrals& a, const Integrals& b, double FaceIntegrals::*what, double scale) {
    double d = 0;
    for (std::size_t k = 0; k < a.size(); ++k)
      if (std::abs(i1[k].*what - i0[k].*what) > group_floor * scale) d += std::abs(a[k].*what - b[k].*what);
    return d / scale;
  };
  c.area_noise_rel = std::max(moved(first0, i0, &FaceIntegrals::area, area_scale), moved(first1, i1, &FaceIntegrals::area, area_scale));
  c.volume_noise_rel = with_volume ? std::max(moved(first0, i0, &FaceIntegrals::volume, volume_scale),
                                              moved(first1, i1, &FaceIntegrals::volume, volume_scale)) : 0.0;
  // The faces that carry a drift still above the bound, for the caller that can leave them unmarked.
  if (blame_to.wanted() && (c.area_drift_rel > property_tolerance_rel || c.volume_drift_rel > property_tolerance_rel)) {
    const std::vector<bool> pick = drift_carriers();
    for (std::size_t k = 0; k < pick.size(); ++k) {
      if (!pick[k]) continue;
      const int index = f1.FindIndex(changed1[k]);
      std::ostringstream why;
      why << "face " << index << " area drift " << std::abs(i1[k].area - i0[k].area) / area_scale;
      if (with_volume) why << ", volume drift " << std::abs(i1[k].volume - i0[k].volume) / volume_scale;
      why << " when marked";
      blame_to.add(brep::FaceBlame::Kind::drift, index, why.str(), changed1[k]);
    }
  }
  c.area_before = total.area;
  c.area_after = total.area + change(&FaceIntegrals::area);
  c.volume_before = total.volume;
  c.volume_after = total.volume + change(&FaceIntegrals::volume);
}

/// The largest distances of one primitive's sample points from its stego match: at the mapped
/// parameters (evaluation) and to the stego geometry (projection).
struct Deviation {
  double eval = 0, projection = 0;
};

/// Of cover surface `pi` (`p`, recorded as `pr`) from stego net `m.stego_index` under orientation
/// `o`; nullopt when a direction does not read as a Möbius image.
std::optional<Deviation> surface_deviation(const brep::Primitive& p, const CoverRecord& record, std::size_t pi,
                                           const brep::StegoNets& nets, const brep::Match& m, std::uint8_t o,
                                           double size) {
  const PrimitiveRecord& pr = record.primitives[pi];
  // A direction without a slot is unmapped: read it as the identity (a closed direction's
  // weights cannot be compared row by row after the reader made it periodic).
  bool slot_u = false, slot_v = false;
  for (const SlotRecord& s : record.slots)
    if (s.primitive == pi) (s.kind == SlotKind::surface_v ? slot_v : slot_u) = true;
  auto identity = [&](Direction d) -> Result<brep::DirectionReading> {
    brep::DirectionReading r;
    r.where = brep::match_direction(pr.kind, pr.orientation, o, d);
    const Handle(Geom_BSplineSurface)& s1 = nets.surfaces[m.stego_index];
    // Bounds(), not the knots: a direction the reader made periodic has a periodic knot layout.
    double ulo, uhi, vlo, vhi;
    s1->Bounds(ulo, uhi, vlo, vhi);
    r.stego_domain = r.where.stego_dir == Direction::u ? Interval{ulo, uhi} : Interval{vlo, vhi};
    return r;
  };
  auto ru = slot_u ? brep::read_direction(pr, Direction::u, nets, m.stego_index, o) : identity(Direction::u);
  auto rv = slot_v ? brep::read_direction(pr, Direction::v, nets, m.stego_index, o) : identity(Direction::v);
  if (!ru || !rv) return std::nullopt;
  const Handle(Geom_BSplineSurface)& s1 = nets.surfaces[m.stego_index];
  // An unmapped direction (closed, periodic) goes by its bounds: its knots may be a periodic
  // layout, in the cover or after a re-read, where KnotVector::domain() does not apply.
  double cu0, cu1, cv0, cv1;
  p.surface->Bounds(cu0, cu1, cv0, cv1);
  const Interval cu{cu0, cu1}, cv{cv0, cv1};
  auto unmapped = [](const brep::DirectionReading& r, Interval cover_domain, double x) {
    const double t = (x - cover_domain.lo) / cover_domain.length();
    return r.where.reversed ? r.stego_domain.hi - t * r.stego_domain.length()
                            : r.stego_domain.lo + t * r.stego_domain.length();
  };
  const bool swapped = ru->where.stego_dir == Direction::v;
  double eval_dev = 0, proj_dev = 0;
  // The stego (u, v) of a cover (u, v) by the fitted maps.
  auto mapped = [&](double u, double v) {
    const double a = slot_u ? brep::stego_parameter(*ru, pr.u, ru->fit.map(u)) : unmapped(*ru, cu, u);
    const double b = slot_v ? brep::stego_parameter(*rv, pr.v, rv->fit.map(v)) : unmapped(*rv, cv, v);
    return swapped ? std::pair{b, a} : std::pair{a, b};
  };
  const auto us = samples_in(slot_u ? pr.u.domain() : cu, eval_samples),
             vs = samples_in(slot_v ? pr.v.domain() : cv, eval_samples);
  for (double u : us)
    for (double v : vs) {
      const auto [a, b] = mapped(u, v);
      eval_dev = std::max(eval_dev, p.surface->Value(u, v).Distance(s1->Value(a, b)));
    }
  // The distance of cover points to the stego surface: Newton from the mapped parameters
  // (any surface point bounds the distance from above, so a small one proves it small);
  // Extrema's global search, set up once per surface, only where that stays above the bound.
  const auto up = samples_in(cu, projection_samples), vp = samples_in(cv, projection_samples);
  double ulo, uhi, vlo, vhi;
  s1->Bounds(ulo, uhi, vlo, vhi);
  std::optional<GeomAPI_ProjectPointOnSurf> projector;
  for (double u : up)
    for (double v : vp) {
      const gp_Pnt target = p.surface->Value(u, v);
      const auto [a, b] = mapped(u, v);
      double d = refine_on_surface(*s1, target, std::clamp(a, ulo, uhi), std::clamp(b, vlo, vhi));
      if (!(d <= shape_tolerance_rel * size)) {
        if (!projector) projector.emplace().Init(s1, ulo, uhi, vlo, vhi, Extrema_ExtAlgo_Grad);
        projector->Perform(target);
        if (projector->NbPoints() > 0) {
          double pu = 0, pv = 0;
          projector->LowerDistanceParameters(pu, pv);
          d = std::min({d, projector->LowerDistance(), refine_on_surface(*s1, target, pu, pv)});
        }
      }
      proj_dev = std::max(proj_dev, d);
    }
  return Deviation{eval_dev, proj_dev};
}

/// Of cover curve `p` (recorded as `pr`), as surface_deviation.
std::optional<Deviation> curve_deviation(const brep::Primitive& p, const PrimitiveRecord& pr,
                                         const brep::StegoNets& nets, const brep::Match& m, std::uint8_t o,
                                         double size) {
  auto r = brep::read_direction(pr, Direction::u, nets, m.stego_index, o);
  if (!r) return std::nullopt;
  const Handle(Geom_BSplineCurve)& c1 = nets.curves[m.stego_index - nets.surfaces.size()];
  double eval_dev = 0, proj_dev = 0;
  for (double u : samples_in(pr.u.domain(), eval_samples * eval_samples))
    eval_dev = std::max(eval_dev, p.curve->Value(u).Distance(c1->Value(brep::stego_parameter(*r, pr.u, r->fit.map(u)))));
  std::optional<GeomAPI_ProjectPointOnCurve> projector;  // as for surfaces
  for (double u : samples_in(pr.u.domain(), projection_samples * projection_samples)) {
    const gp_Pnt target = p.curve->Value(u);
    const double t = std::clamp(brep::stego_parameter(*r, pr.u, r->fit.map(u)), c1->FirstParameter(), c1->LastParameter());
    double d = refine_on_curve(*c1, target, t);
    if (!(d <= shape_tolerance_rel * size)) {
      if (!projector) projector.emplace().Init(c1, c1->FirstParameter(), c1->LastParameter());
      projector->Perform(target);
      if (projector->NbPoints() > 0)
        d = std::min({d, projector->LowerDistance(), refine_on_curve(*c1, target, projector->LowerDistanceParameter())});
    }
    proj_dev = std::max(proj_dev, d);
  }
  return Deviation{eval_dev, proj_dev};
}

/// The deviations of each markable primitive from its match in the stego (evaluation at mapped
/// parameters, projection), of the changed faces' boundaries, and the primitive counts.
Result<void> check_deviations(const TopoDS_Shape& cover, const TopoDS_Shape& stego, const Compared& compared,
                              const brep::Model* marked, MarkCheck& c) {
  const auto& [f0, f1, e0, e1, v0, v1, o0, o1, corresponds, changed, changed0, changed1] = compared;
  // Deviations of each markable primitive from its match in the stego: those of the model that
  // was marked (its record is the cover's), else every markable primitive of the cover.
  Result<brep::Model> discovered = marked && corresponds ? Result<brep::Model>(brep::Model{}) : brep::discover(cover);
  if (!discovered) return fail(discovered.error().code, discovered.error().message);
  const CoverRecord& record = marked && corresponds ? marked->survey.record : discovered->survey.record;
  const std::vector<brep::Primitive> primitives =
      marked && corresponds ? cover_primitives(*marked, f0, f1, e0, e1) : std::move(discovered->primitives);
  const double size = record.model_size > 0 ? record.model_size : 1.0;
  if (corresponds) c.max_boundary_deviation_rel = boundary_deviation(changed0, changed1) / size;
  const brep::StegoNets nets = brep::all_nets(stego);
  const auto matches = brep::match(record, nets);
  for (std::size_t pi = 0; pi < primitives.size(); ++pi) {
    const brep::Primitive& p = primitives[pi];
    const PrimitiveRecord& pr = record.primitives[pi];
    const auto& m = matches[pi];
    if (!m || (p.kind == PrimitiveKind::surface ? p.surface.IsNull() : p.curve.IsNull())) {
      ++c.primitives_unmatched;
      continue;
    }
    ++c.primitives_compared;
    // As extraction does: a symmetric net matches under several orientations; the cover's own
    // orientation is the right one when it is among them.
    std::uint8_t o = m->stego_orientations.front();
    for (std::uint8_t cand : m->stego_orientations)
      if (cand == pr.orientation) o = cand;
    const std::optional<Deviation> d = p.kind == PrimitiveKind::surface
                                           ? surface_deviation(p, record, pi, nets, *m, o, size)
                                           : curve_deviation(p, pr, nets, *m, o, size);
    if (!d) {
      ++c.primitives_unmatched;
      continue;
    }
    c.max_eval_deviation_rel = std::max(c.max_eval_deviation_rel, d->eval / size);
    c.max_projection_deviation_rel = std::max(c.max_projection_deviation_rel, d->projection / size);
  }
  return {};
}

Result<MarkCheck> check(const TopoDS_Shape& cover, const TopoDS_Shape& stego, const brep::Model* marked,
                        std::vector<brep::FaceBlame>* blame, const PairedRule* paired = nullptr,
                        const std::function<void()>& after_validity = {}) {
  return occt::guarded("check_mark", [&]() -> Result<MarkCheck> {
    if (cover.IsNull() || stego.IsNull()) return fail(Errc::invalid_argument, "check_mark: null shape");
    MarkCheck c;
    const Compared compared = compare_topology(cover, stego, c);
    Attribution blame_to{blame && marked && compared.corresponds ? blame : nullptr, marked, std::nullopt};
    check_validity(cover, stego, compared, blame_to, c);
    if (after_validity) after_validity();
    check_properties(cover, compared, marked, paired, blame_to, c);
    if (auto d = check_deviations(cover, stego, compared, marked, c); !d) return fail(d.error().code, d.error().message);
    return c;
  });
}

}  // namespace

Result<MarkCheck> check_mark(const TopoDS_Shape& cover, const TopoDS_Shape& stego) {
  return check(cover, stego, nullptr, nullptr);
}

Result<MarkCheck> brep::check_marked_model(const TopoDS_Shape& cover, const TopoDS_Shape& stego, const Model& marked,
                                           std::span<const MobiusMap> maps, std::vector<FaceBlame>* blame,
                                           AreaIntegrator integrator, const std::function<void()>& after_validity) {
  if (maps.size() != marked.survey.record.slots.size())
    return fail(Errc::invalid_argument, "check_marked_model: " + std::to_string(maps.size()) + " maps for " +
                                            std::to_string(marked.survey.record.slots.size()) + " slots");
  const PairedRule rule{maps};
  return check(cover, stego, &marked, blame, integrator == AreaIntegrator::paired ? &rule : nullptr, after_validity);
}

}  // namespace knotmark
