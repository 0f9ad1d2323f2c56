// Which directions of the candidates can carry a slot: those whose map is exact on the surface or
// curve, on every pcurve that follows it, and reachable by every offset of the code (candidates.h).
#include <BRepAdaptor_Curve.hxx>
#include <BRepLib_CheckCurveOnSurface.hxx>
#include <BRep_Tool.hxx>
#include <BndLib_Add2dCurve.hxx>
#include <Bnd_Box2d.hxx>
#include <Geom2dAdaptor_Curve.hxx>
#include <Geom2dInt_GInter.hxx>
#include <Geom2d_BSplineCurve.hxx>
#include <Geom2d_BezierCurve.hxx>
#include <Geom2d_Line.hxx>
#include <Geom_Plane.hxx>
#include <IntRes2d_Domain.hxx>
#include <IntRes2d_IntersectionPoint.hxx>
#include <IntRes2d_IntersectionSegment.hxx>
#include <Standard_Failure.hxx>
#include <TopExp_Explorer.hxx>
#include <TopoDS.hxx>
#include <TopoDS_Vertex.hxx>

#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <utility>

#include "brep/candidates.h"

namespace knotmark::brep {
namespace {

/// Whether the first and last pole rows along a direction coincide (a closed direction).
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

/// Whether a stored pcurve has an exact B-spline form on the same parameter, and its degree.
std::optional<SkipReason> pcurve_problem(const Handle(Geom2d_Curve)& stored, bool surface_mapped) {
  if (stored.IsNull()) return std::nullopt;
  const Handle(Geom2d_Curve) c = unwrap(stored);
  int degree = 0;
  if (c->IsKind(STANDARD_TYPE(Geom2d_Line))) degree = 1;
  else if (auto b = Handle(Geom2d_BSplineCurve)::DownCast(c)) degree = b->Degree();
  else if (auto z = Handle(Geom2d_BezierCurve)::DownCast(c)) degree = z->Degree();
  else return SkipReason::pcurve_not_exact;  // conics change parameter when converted; offsets are approximated
  if (surface_mapped && 2 * degree > max_bspline_degree) return SkipReason::pcurve_degree_high;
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

/// Whether the edge's pcurve on the face stays within the edge tolerance of its 3D curve everywhere:
/// BRepCheck samples 23 parameters, which a curve map moves, and BRepLib_CheckCurveOnSurface may
/// stop short of the maximum (soarm100__Wrist_Roll_Pitch_08i), so a uniform scan refines it.
///
/// The verdict is a conjunction of the check and the scans, which only read the shape, so their
/// order cannot change it. The scan runs first: it costs about a twentieth of the check and, on the
/// corpus, rejects every edge the check rejects. Should the scan throw, the check decides, and the
/// scan runs again (throwing again) only if the check passes.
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

}  // namespace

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


void rule_out_surface_pcurves(Candidates& candidates) {
  for (Candidate& c : candidates.surfaces) {
    if (!c.markable()) continue;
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
}

void check_curve_uses(Candidate& c) {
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
}

void rule_out_unreachable(Candidates& candidates, const OffsetCode& code) {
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
  for (Candidate& c : candidates.surfaces) {
    if (c.p.surface.IsNull()) continue;
    if (!c.problem[0] && !reachable(u_knots(*c.p.surface))) c.problem[0] = SkipReason::reference_near_end;
    if (!c.problem[1] && !reachable(v_knots(*c.p.surface))) c.problem[1] = SkipReason::reference_near_end;
  }
  for (Candidate& c : candidates.curves)
    if (c.markable() && !reachable(knots_of(*c.p.curve))) c.problem[0] = SkipReason::reference_near_end;
}

void rule_out_duplicates(Candidates& candidates, double size, double key_size) {
  std::map<std::pair<Fingerprint, std::array<std::int64_t, 3>>, std::vector<Candidate*>> groups;
  const double aq = key_size * order_quantum_rel;
  auto add = [&](Candidate& c, const NetPrint& np, const std::vector<TopoDS_Shape>& owners) {
    const auto a = anchor_of(owners);
    groups[{np.fingerprint, {quantized(a[0], aq), quantized(a[1], aq), quantized(a[2], aq)}}].push_back(&c);
  };
  for (Candidate& c : candidates.surfaces)
    if (c.markable())
      add(c, print_surface(*c.p.surface, size), std::vector<TopoDS_Shape>(c.p.faces.begin(), c.p.faces.end()));
  for (Candidate& c : candidates.curves)
    if (c.markable())
      add(c, print_curve(*c.p.curve, size), std::vector<TopoDS_Shape>(c.p.edges.begin(), c.p.edges.end()));
  for (auto& [key, members] : groups)
    if (members.size() > 1)
      for (Candidate* c : members)
        for (auto& pr : c->problem)
          if (!pr) pr = SkipReason::duplicate_net;
}

void list_ruled_out(const Candidates& candidates, std::vector<SkippedPrimitive>& skipped) {
  for (std::size_t i = 0; i < candidates.surfaces.size(); ++i) {
    const Candidate& c = candidates.surfaces[i];
    if (c.p.surface.IsNull()) continue;
    for (int d = 0; d < 2; ++d)
      if (c.problem[d]) skipped.push_back({"surface " + std::to_string(i) + (d == 0 ? " (u)" : " (v)"), *c.problem[d]});
  }
  for (std::size_t i = 0; i < candidates.curves.size(); ++i) {
    const Candidate& c = candidates.curves[i];
    if (!c.p.curve.IsNull() && c.problem[0]) skipped.push_back({"curve " + std::to_string(i), *c.problem[0]});
  }
}

}  // namespace knotmark::brep
