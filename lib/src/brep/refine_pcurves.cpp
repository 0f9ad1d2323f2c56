// Pcurves refined at the surface's knot lines, for BRepGProp (docs/brep.md, "Area drift of a marked face").
//
// BRepGProp_Gauss::Compute (OCCT 7.6, BRepGProp_Gauss.cxx) integrates a face as ∮ F(u, v) dv along
// each pcurve, F the u-integral of |S_u × S_v| from the UV box's u min, split at the surface's
// u-knots (BRepGProp_Face::UKnots). The outer integral is split only at the pcurve's own knots
// (BRepGProp_Face::LKnots: a B-spline's knots; a line, a Bézier and any other curve give just its
// two ends), with a Gauss order from its degree (LIntOrder), and refined adaptively from there.
// Across a v-knot line of a C1 surface F has a kink, across a u-knot line a jump of its second
// derivative; inside a span the difference of the two Gauss rules can miss that, and the
// subdivision stops on a wrong value. A knot of the pcurve at the crossing puts the kink on a
// break. Knot insertion is exact (Boehm: the same curve, the poles are convex combinations), so
// the copy bounds the same face up to rounding.
#include "brep/refine_pcurves.h"

#include <BRepBuilderAPI_Copy.hxx>
#include <BRep_Builder.hxx>
#include <BRep_Tool.hxx>
#include <Geom2d_BezierCurve.hxx>
#include <Geom2d_Line.hxx>
#include <Precision.hxx>
#include <TColStd_Array1OfInteger.hxx>
#include <TColStd_Array1OfReal.hxx>
#include <TColgp_Array1OfPnt2d.hxx>
#include <TopExp.hxx>
#include <TopTools_IndexedMapOfShape.hxx>
#include <TopoDS.hxx>
#include <TopoDS_Edge.hxx>

#include <algorithm>
#include <cmath>

#include "brep/model.h"

namespace knotmark::brep {
namespace {

/// Samples per pcurve span, per degree + 1: a span of degree d meets a line at most d times
/// (numerator of degree d), so 4 (d + 1) intervals separate the crossings of any span that is not
/// nearly tangent to the line; a double crossing missed between two samples is a near-tangency,
/// where the kink is all but absent.
constexpr int samples_per_degree = 4;
/// A crossing this close (relative to the pcurve's range) to a pcurve knot, an end or another
/// crossing is not inserted: the kink is already (almost) on a break.
constexpr double crossing_gap_rel = 1e-12;
/// ... and never closer than this in absolute terms: BRepGProp_Gauss drops an interval shorter
/// than its EPS_PARAM (1e-12) instead of integrating it.
constexpr double crossing_gap_abs = 1e-11;

/// The knot lines of `surface` in one direction that can meet the range [lo, hi]: the interior
/// knots, or in a periodic direction every knot repeated by the period over [lo, hi].
std::vector<double> knot_lines(const Geom_BSplineSurface& surface, bool along_u, double lo, double hi) {
  const int n = along_u ? surface.NbUKnots() : surface.NbVKnots();
  auto knot = [&](int i) { return along_u ? surface.UKnot(i) : surface.VKnot(i); };
  std::vector<double> out;
  if (!(along_u ? surface.IsUPeriodic() : surface.IsVPeriodic())) {
    for (int i = 2; i < n; ++i) out.push_back(knot(i));
    return out;
  }
  const double period = along_u ? surface.UPeriod() : surface.VPeriod();
  if (!(period > 0)) return out;
  for (int i = 1; i < n; ++i) {  // the last knot is the first one period on
    const double k = knot(i);
    for (double m = std::floor((lo - k) / period); k + m * period <= hi; m += 1.0) out.push_back(k + m * period);
  }
  std::sort(out.begin(), out.end());
  return out;
}

/// The root of coord(c(t)) − line in [a, b], where the two ends lie on opposite sides. Bisection
/// (not Newton): it cannot leave the bracket, and 60 steps of a 2-D evaluation cost nothing here.
double bisect(const Geom2d_BSplineCurve& c, int coord, double line, double a, double b) {
  const bool a_below = c.Value(a).Coord(coord) < line;
  for (int step = 0; step < 60; ++step) {
    const double mid = 0.5 * (a + b);
    if (mid <= a || mid >= b) break;
    const double g = c.Value(mid).Coord(coord) - line;
    if (g == 0) return mid;
    ((g < 0) == a_below ? a : b) = mid;
  }
  return 0.5 * (a + b);
}

/// A B-spline copy of a line on [first, last] (degree 1, two poles: t ↦ P(first) + (t − first)/
/// (last − first)·(P(last) − P(first)), the line's own parameterization) or of a Bézier curve
/// (one span on its [0, 1]); null for another kind. Written here because Geom2dConvert's line
/// conversion is documented by its trimmed range only, and we need the parameter kept.
Handle(Geom2d_BSplineCurve) as_bspline(const Handle(Geom2d_Curve)& basis, double first, double last) {
  if (auto b = Handle(Geom2d_BSplineCurve)::DownCast(basis)) return Handle(Geom2d_BSplineCurve)::DownCast(b->Copy());
  TColStd_Array1OfReal knots(1, 2);
  TColStd_Array1OfInteger mults(1, 2);
  if (auto line = Handle(Geom2d_Line)::DownCast(basis)) {
    if (Precision::IsInfinite(first) || Precision::IsInfinite(last) || !(last > first)) return {};
    TColgp_Array1OfPnt2d poles(1, 2);
    poles(1) = line->Value(first), poles(2) = line->Value(last);
    knots(1) = first, knots(2) = last;
    mults(1) = mults(2) = 2;
    return new Geom2d_BSplineCurve(poles, knots, mults, 1);
  }
  if (auto z = Handle(Geom2d_BezierCurve)::DownCast(basis)) {
    knots(1) = 0, knots(2) = 1;
    mults(1) = mults(2) = z->Degree() + 1;
    if (!z->IsRational()) return new Geom2d_BSplineCurve(z->Poles(), knots, mults, z->Degree());
    TColStd_Array1OfReal weights(1, z->NbPoles());
    z->Weights(weights);
    return new Geom2d_BSplineCurve(z->Poles(), weights, knots, mults, z->Degree());
  }
  return {};
}

}  // namespace

std::vector<double> knot_line_crossings(const Geom2d_BSplineCurve& pcurve, double first, double last,
                                        const Geom_BSplineSurface& surface) {
  std::vector<double> out;
  if (!(last > first)) return out;
  // The spans of the pcurve on [first, last] and samples along each; breaks[i]: sample i is an
  // end or a pcurve knot.
  std::vector<double> ends{first};
  for (int i = 1; i <= pcurve.NbKnots(); ++i)
    if (pcurve.Knot(i) > first && pcurve.Knot(i) < last) ends.push_back(pcurve.Knot(i));
  ends.push_back(last);
  const int per_span = samples_per_degree * (pcurve.Degree() + 1);
  std::vector<double> t;
  std::vector<gp_Pnt2d> p;
  std::vector<bool> breaks;
  for (std::size_t s = 0; s + 1 < ends.size(); ++s)
    for (int k = 0; k < per_span; ++k) {
      t.push_back(ends[s] + (ends[s + 1] - ends[s]) * double(k) / double(per_span));
      breaks.push_back(k == 0);
    }
  t.push_back(last);
  breaks.push_back(true);
  for (double x : t) p.push_back(pcurve.Value(x));

  for (int coord = 1; coord <= 2; ++coord) {  // 1: u, 2: v
    double lo = p.front().Coord(coord), hi = lo;
    for (const gp_Pnt2d& q : p) lo = std::min(lo, q.Coord(coord)), hi = std::max(hi, q.Coord(coord));
    const std::vector<double> lines = knot_lines(surface, coord == 1, lo, hi);
    if (lines.empty()) continue;
    for (std::size_t i = 0; i + 1 < t.size(); ++i) {
      const double a = p[i].Coord(coord), b = p[i + 1].Coord(coord);
      // Lines strictly between two samples: one root each between them (bracketed).
      for (auto k = std::upper_bound(lines.begin(), lines.end(), std::min(a, b)); k != lines.end() && *k < std::max(a, b); ++k)
        out.push_back(bisect(pcurve, coord, *k, t[i], t[i + 1]));
      // A sample exactly on a line, with its neighbours on either side: that sample.
      if (i > 0 && !breaks[i] && std::binary_search(lines.begin(), lines.end(), a) &&
          (p[i - 1].Coord(coord) - a) * (b - a) < 0)
        out.push_back(t[i]);
    }
  }
  // Not near a break already there (ends, pcurve knots) or another crossing.
  const double gap = std::max(crossing_gap_rel * (last - first), crossing_gap_abs);
  std::sort(out.begin(), out.end());
  std::vector<double> kept;
  for (double x : out) {
    const auto near = std::lower_bound(ends.begin(), ends.end(), x);
    const bool by_break = (near != ends.end() && *near - x < gap) || (near != ends.begin() && x - *(near - 1) < gap);
    if (by_break || (!kept.empty() && x - kept.back() < gap)) continue;
    kept.push_back(x);
  }
  return kept;
}

Handle(Geom2d_BSplineCurve) refined_at_knot_lines(const Handle(Geom2d_Curve)& pcurve, double first, double last,
                                                  const Geom_BSplineSurface& surface) {
  if (pcurve.IsNull()) return {};
  Handle(Geom2d_BSplineCurve) c = as_bspline(unwrap(pcurve), first, last);
  if (c.IsNull() || c->IsPeriodic()) return {};  // periodic pcurves: rare, their spans repeat; left as they are
  const std::vector<double> at = knot_line_crossings(*c, first, last, surface);
  if (at.empty()) return {};
  for (double x : at)
    if (x > c->FirstParameter() && x < c->LastParameter()) c->InsertKnot(x, 1, 0.0);
  return c;
}

TopoDS_Face knot_line_refined(const TopoDS_Face& face) {
  TopLoc_Location loc;
  const Handle(Geom_Surface) stored = BRep_Tool::Surface(face, loc);
  if (stored.IsNull()) return face;
  const Handle(Geom_BSplineSurface) surface = Handle(Geom_BSplineSurface)::DownCast(unwrap(stored));
  if (surface.IsNull()) return face;
  // The new pcurves, by edge index in TopExp::MapShapes order (the copy explores in the same
  // order); for a seam both sides, FORWARD first (BRep_Builder::UpdateEdge's C1, C2).
  struct Refined {
    int edge = 0;
    Handle(Geom2d_Curve) forward, reversed;  ///< reversed: only on a seam
    double first = 0, last = 0;
  };
  // Read and written through the surface and its location, not the face: BRep_Tool's face
  // overload flips the edge for a REVERSED face, BRep_Builder::UpdateEdge's does not, so a seam's
  // two pcurves would come back swapped (the face's area then changes sign).
  std::vector<Refined> refined;
  TopTools_IndexedMapOfShape edges;
  TopExp::MapShapes(face, TopAbs_EDGE, edges);
  for (int i = 1; i <= edges.Extent(); ++i) {
    const TopoDS_Edge e = TopoDS::Edge(edges(i));
    Refined r;
    r.edge = i;
    const Handle(Geom2d_Curve) forward =
        BRep_Tool::CurveOnSurface(TopoDS::Edge(e.Oriented(TopAbs_FORWARD)), stored, loc, r.first, r.last);
    if (forward.IsNull()) continue;
    const Handle(Geom2d_Curve) new_forward = refined_at_knot_lines(forward, r.first, r.last, *surface);
    r.forward = new_forward.IsNull() ? forward : Handle(Geom2d_Curve)(new_forward);
    bool changed = !new_forward.IsNull();
    if (BRep_Tool::IsClosed(e, stored, loc)) {
      double f = 0, l = 0;
      const Handle(Geom2d_Curve) reversed =
          BRep_Tool::CurveOnSurface(TopoDS::Edge(e.Oriented(TopAbs_REVERSED)), stored, loc, f, l);
      const Handle(Geom2d_Curve) new_reversed = refined_at_knot_lines(reversed, f, l, *surface);
      r.reversed = new_reversed.IsNull() ? reversed : Handle(Geom2d_Curve)(new_reversed);
      changed = changed || !new_reversed.IsNull();
    }
    if (changed) refined.push_back(r);
  }
  if (refined.empty()) return face;
  // A copy of the topology only (copyGeom false): the geometry handles are shared, and the copy's
  // edges get the new pcurves, so nothing the caller holds is modified.
  BRepBuilderAPI_Copy copy(face, Standard_False, Standard_False);
  const TopoDS_Face out = TopoDS::Face(copy.Shape());
  TopTools_IndexedMapOfShape copied;
  TopExp::MapShapes(out, TopAbs_EDGE, copied);
  TopLoc_Location out_loc;
  const Handle(Geom_Surface)& out_surface = BRep_Tool::Surface(out, out_loc);
  BRep_Builder builder;
  for (const Refined& r : refined) {
    const TopoDS_Edge e = TopoDS::Edge(copied(r.edge).Oriented(TopAbs_FORWARD));
    const double tolerance = BRep_Tool::Tolerance(e);
    if (r.reversed.IsNull()) builder.UpdateEdge(e, r.forward, out_surface, out_loc, tolerance);
    else builder.UpdateEdge(e, r.forward, r.reversed, out_surface, out_loc, tolerance);
    builder.Range(e, out_surface, out_loc, r.first, r.last);  // UpdateEdge takes the 3D curve's range
  }
  return out;
}

}  // namespace knotmark::brep
