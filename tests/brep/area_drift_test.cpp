// Area drift of a marked face whose pcurve runs outside the surface's parameter range
// (docs/brep.md, "Area drift of a marked face"; the cornetta face 84 case, built here).
//
// Given a B-spline face whose edge runs just outside u = 1 and ends 2 ulps inside it (OCCT's
// reader computes such pcurves, cornetta), When its surface is marked with every symbol, Then the
// face's UV box (BRepTools::UVBounds, what BRepGProp clamps the boundary to) stays within the
// surface and BRepGProp's area equals the cover's to 1e-10. Before the fix an end point that
// rounded onto u = 1 left that edge's box unclamped (BRepTools::AddUVBounds tests a strict
// straddle) and the area moved by the excursion's 2e-5 of the face.
//
// And OCCT's own limit behind occt__trj3_s1-id-203: BRepGProp's adaptive area of a face changes
// when a pcurve is refined exactly, if it crosses knot lines of a C1 surface; check_mark therefore
// integrates a copy whose pcurves have knots at those crossings (lib/src/brep/refine_pcurves.h),
// which agrees with an independent quadrature to rounding.
#include <gtest/gtest.h>

#include <BRepBuilderAPI_MakeEdge.hxx>
#include <BRepCheck_Analyzer.hxx>
#include <BRepBuilderAPI_MakeFace.hxx>
#include <BRepBuilderAPI_MakeWire.hxx>
#include <BRepGProp_Domain.hxx>
#include <BRepGProp_Face.hxx>
#include <BRepGProp_Sinert.hxx>
#include <BRepLib.hxx>
#include <BRepTools.hxx>
#include <BRep_Builder.hxx>
#include <BRep_Tool.hxx>
#include <Geom2dAPI_Interpolate.hxx>
#include <Geom2d_BSplineCurve.hxx>
#include <Geom2d_BezierCurve.hxx>
#include <Geom2d_Line.hxx>
#include <Geom_BSplineSurface.hxx>
#include <TColStd_Array1OfInteger.hxx>
#include <TColStd_Array1OfReal.hxx>
#include <TColgp_Array1OfPnt2d.hxx>
#include <TColgp_Array2OfPnt.hxx>
#include <TColgp_HArray1OfPnt2d.hxx>
#include <TopExp.hxx>
#include <TopExp_Explorer.hxx>
#include <TopTools_IndexedMapOfShape.hxx>
#include <TopoDS.hxx>
#include <math.hxx>
#include <math_Vector.hxx>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <vector>

#include "fixtures.h"
#include "brep/refine_pcurves.h"
#include "knotmark/brep.h"

namespace knotmark::test {
namespace {

/// How far the edge runs beyond u = 1, as on cornetta face 84 (3.5e-5 there).
constexpr double excursion = 3.5e-5;

/// A gently curved biquadratic Bézier patch on [0, 1]² (no interior knot: BRepGProp's integrand
/// is smooth, so its area is exact to rounding and only the domain can move it).
Handle(Geom_BSplineSurface) patch() {
  TColgp_Array2OfPnt poles(1, 3, 1, 3);
  for (int i = 1; i <= 3; ++i)
    for (int j = 1; j <= 3; ++j)
      poles(i, j) = gp_Pnt(10.0 * (i - 1), 10.0 * (j - 1), 2.0 * std::sin(0.7 * i + 0.3 * j * j));
  TColStd_Array1OfReal knots(1, 2);
  knots(1) = 0, knots(2) = 1;
  TColStd_Array1OfInteger mults(1, 2);
  mults(1) = 3, mults(2) = 3;
  return new Geom_BSplineSurface(poles, knots, knots, mults, mults, 2, 2);
}

Handle(Geom2d_BSplineCurve) segment(const gp_Pnt2d& a, const gp_Pnt2d& b) {
  TColgp_Array1OfPnt2d poles(1, 2);
  poles(1) = a, poles(2) = b;
  TColStd_Array1OfReal knots(1, 2);
  knots(1) = 0, knots(2) = 1;
  TColStd_Array1OfInteger mults(1, 2);
  mults(1) = 2, mults(2) = 2;
  return new Geom2d_BSplineCurve(poles, knots, mults, 1);
}

/// The face bounded by four straight pcurves; the right one leaves u = 1 by `excursion` at its
/// start and ends 2 ulps inside it.
TopoDS_Face face_beyond_bound() {
  const Handle(Geom_BSplineSurface) s = patch();
  const double just_inside = std::nextafter(std::nextafter(1.0, 0.0), 0.0);
  const gp_Pnt2d p[4] = {{0.2, 0.2}, {1.0 + excursion, 0.2}, {just_inside, 0.8}, {0.2, 0.8}};
  BRepBuilderAPI_MakeWire wire;
  for (int k = 0; k < 4; ++k) wire.Add(BRepBuilderAPI_MakeEdge(segment(p[k], p[(k + 1) % 4]), s).Edge());
  BRepBuilderAPI_MakeFace face(s, wire.Wire());
  TopoDS_Face f = face.Face();
  BRepLib::BuildCurves3d(f);
  return f;
}

/// BRepGProp's adaptive area (check_mark's request by default).
double area(const TopoDS_Face& f, double eps = 1e-10) {
  BRepGProp_Face bf(f);
  BRepGProp_Domain bd(f);
  BRepGProp_Sinert g;
  g.Perform(bf, bd, eps);
  return g.Mass();
}

double umax_of_uv_box(const TopoDS_Face& f) {
  double u1, u2, v1, v2;
  BRepTools::UVBounds(f, u1, u2, v1, v2);
  return u2;
}

TEST(BrepAreaDrift, PcurveBeyondTheBoundKeepsItsSideAndTheArea) {
  const TopoDS_Face cover = face_beyond_bound();
  ASSERT_FALSE(cover.IsNull());
  // Given: the cover's UV box is clamped to u = 1 (the right edge's box straddles the bound).
  ASSERT_EQ(umax_of_uv_box(cover), 1.0);
  const double cover_area = area(cover);
  auto sv = survey(cover);
  ASSERT_TRUE(sv) << sv.error().message;
  ASSERT_GE(sv->surface_slots, 1u) << "the patch must carry a surface slot";
  const OffsetCode code;
  std::size_t moved_end = 0;  // symbols whose exact image lands the edge's end within 1 ulp of u = 1
  for (std::uint32_t symbol = 0; symbol < (1u << code.bits); ++symbol) {
    SCOPED_TRACE("symbol " + std::to_string(symbol));
    auto stego = deep_copy(cover);
    ASSERT_TRUE(stego);
    const std::vector<std::uint32_t> symbols(sv->slots(), symbol);
    auto report = embed(*stego, symbols, code);
    ASSERT_TRUE(report) << report.error().message;
    const TopoDS_Face marked = TopoDS::Face(*stego);
    // When marked, Then the box stays clamped and the area agrees.
    EXPECT_EQ(umax_of_uv_box(marked), 1.0);
    const double a = area(marked);
    EXPECT_LE(std::abs(a - cover_area), 1e-10 * cover_area) << "cover " << cover_area << ", stego " << a;
    TopTools_IndexedMapOfShape edges;
    TopExp::MapShapes(marked, TopAbs_EDGE, edges);
    for (int i = 1; i <= edges.Extent(); ++i) {
      double t0, t1;
      const auto c = BRep_Tool::CurveOnSurface(TopoDS::Edge(edges(i)), marked, t0, t1);
      const double u = c->Value(t1).X();
      if (u < 1.0 && u > 1.0 - 4e-16) ++moved_end;
    }
  }
  std::cout << "[area drift] " << moved_end << " of " << (1u << code.bits) << " symbols: end point kept below u = 1\n";
}


/// A biquadratic surface on [0, 1]² with `spans` knot spans per direction (simple knots: C1).
Handle(Geom_BSplineSurface) wavy_patch(int spans) {
  const int n = spans + 2;
  TColgp_Array2OfPnt poles(1, n, 1, n);
  for (int i = 1; i <= n; ++i)
    for (int j = 1; j <= n; ++j)
      poles(i, j) = gp_Pnt(10.0 * (i - 1), 10.0 * (j - 1), 6.0 * std::sin(1.3 * i + 0.7 * j * j) + 3.0 * (i % 2));
  TColStd_Array1OfReal knots(1, spans + 1);
  TColStd_Array1OfInteger mults(1, spans + 1);
  for (int i = 1; i <= spans + 1; ++i) knots(i) = double(i - 1) / spans, mults(i) = 1;
  mults(1) = mults(spans + 1) = 3;
  return new Geom_BSplineSurface(poles, knots, knots, mults, mults, 2, 2);
}

/// The face [0, 1]² minus a hole whose pcurve is a cubic interpolating 22 points of an ellipse.
struct FaceWithHole {
  TopoDS_Face face;
  TopoDS_Edge hole;
  Handle(Geom2d_BSplineCurve) hole_pcurve;
};
FaceWithHole face_with_hole(const Handle(Geom_BSplineSurface)& s) {
  BRepBuilderAPI_MakeWire outer;
  const gp_Pnt2d c[4] = {{0, 0}, {1, 0}, {1, 1}, {0, 1}};
  for (int k = 0; k < 4; ++k) outer.Add(BRepBuilderAPI_MakeEdge(segment(c[k], c[(k + 1) % 4]), s).Edge());
  constexpr int points = 22;
  Handle(TColgp_HArray1OfPnt2d) p = new TColgp_HArray1OfPnt2d(1, points);
  for (int i = 1; i <= points; ++i) {
    const double a = 2 * M_PI * (i - 1) / points;
    p->SetValue(i, gp_Pnt2d(0.5 + 0.33 * std::cos(a), 0.47 + 0.3 * std::sin(a)));
  }
  Geom2dAPI_Interpolate interpolate(p, Standard_True, 1e-9);
  interpolate.Perform();
  FaceWithHole out;
  out.hole_pcurve = interpolate.Curve();
  out.hole_pcurve->SetNotPeriodic();
  out.hole = BRepBuilderAPI_MakeEdge(out.hole_pcurve, s, out.hole_pcurve->FirstParameter(),
                                     out.hole_pcurve->LastParameter()).Edge();
  TopoDS_Wire hole_wire = BRepBuilderAPI_MakeWire(out.hole).Wire();
  hole_wire.Reverse();
  BRepBuilderAPI_MakeFace face(s, outer.Wire());
  face.Add(hole_wire);
  out.face = face.Face();
  BRepLib::BuildCurves3d(out.face);
  return out;
}

/// The parameters in [t0, t1] where coordinate `coord` (1: u, 2: v) of c crosses `line`: the
/// test's own search (2000 samples, 60 bisection steps), independent of refine_pcurves.cpp.
std::vector<double> crossings_by_scan(const Geom2d_Curve& c, double t0, double t1, int coord, double line) {
  constexpr int samples = 2000;
  auto side = [&](double t) { return c.Value(t).Coord(coord) - line; };
  std::vector<double> out;
  for (int q = 1; q <= samples; ++q) {
    double lo = t0 + (t1 - t0) * (q - 1) / samples, hi = t0 + (t1 - t0) * q / samples;
    if ((side(lo) < 0) == (side(hi) < 0)) continue;
    const bool below = side(lo) < 0;
    for (int b = 0; b < 60; ++b) {
      const double mid = 0.5 * (lo + hi);
      ((side(mid) < 0) == below ? lo : hi) = mid;
    }
    out.push_back(0.5 * (lo + hi));
  }
  return out;
}

/// The relative change of BRepGProp's area (eps 1e-14) when the hole's pcurve gets knots where it
/// crosses the lines u, v = 1/4, 1/2, 3/4 (the interior knot lines of the 4-span surface): an exact
/// refinement (same points, same parameter).
double area_change_under_refinement(int spans) {
  const Handle(Geom_BSplineSurface) s = wavy_patch(spans);
  const FaceWithHole f = face_with_hole(s);
  BRepGProp_Face bf0(f.face);
  BRepGProp_Domain bd0(f.face);
  BRepGProp_Sinert before;
  before.Perform(bf0, bd0, 1e-14);
  Handle(Geom2d_BSplineCurve) refined = Handle(Geom2d_BSplineCurve)::DownCast(f.hole_pcurve->Copy());
  const double t0 = refined->FirstParameter(), t1 = refined->LastParameter();
  // The cuts are the lines of the 4-span surface on both surfaces, so the control (1 span)
  // gets the same refinement on a smooth integrand.
  for (int i = 1; i < 4; ++i)
    for (int coord = 1; coord <= 2; ++coord)
      for (double t : crossings_by_scan(*f.hole_pcurve, t0, t1, coord, i / 4.0)) refined->InsertKnot(t, 1, 0.0);
  double first = 0, last = 0;
  BRep_Tool::Range(f.hole, f.face, first, last);
  BRep_Builder builder;
  builder.UpdateEdge(f.hole, refined, f.face, BRep_Tool::Tolerance(f.hole));
  builder.Range(f.hole, f.face, first, last);
  BRepGProp_Face bf1(f.face);
  BRepGProp_Domain bd1(f.face);
  BRepGProp_Sinert after;
  after.Perform(bf1, bd1, 1e-14);
  return std::abs(after.Mass() - before.Mass()) / before.Mass();
}

// Given a face on a C1 surface whose degree-3 hole pcurve crosses knot lines inside its spans,
// When that pcurve is refined exactly, Then BRepGProp's area moves far beyond the check's 1e-10
// (OCCT 7.6.3: BRepGProp_Gauss cuts the boundary integral only at the pcurve's own knots, with a
// Gauss order from its degree; docs/brep.md). The same face on a surface without interior knots
// (a smooth integrand), refined at the same parameters, keeps its area. This pins OCCT's behaviour: if it fails because the first
// change became small, OCCT got better, and occt__trj3_s1-id-203 may leave the known defects.
TEST(BrepAreaDrift, OcctLimitAreaDependsOnHowAPcurveCrossesKnotLines) {
  const double smooth = area_change_under_refinement(1);
  const double kinked = area_change_under_refinement(4);
  std::cout << "[area drift] exact refinement of the hole pcurve moves BRepGProp's area by " << kinked
            << " (C1 surface, 4 spans) and " << smooth << " (no interior knot)\n";
  EXPECT_LT(smooth, 1e-12);
  EXPECT_GT(kinked, 1e-9);
}


/// Gauss–Legendre points per piece of the independent quadrature: every piece has a smooth
/// integrand, so 20 points are exact to rounding on these low-degree pieces.
constexpr int reference_gauss_points = 20;

/// ∫_a^b f by `reference_gauss_points` Gauss–Legendre points.
template <class F>
double gauss(double a, double b, F&& f) {
  math_Vector x(1, reference_gauss_points), w(1, reference_gauss_points);
  math::GaussPoints(reference_gauss_points, x);
  math::GaussWeights(reference_gauss_points, w);
  const double m = 0.5 * (a + b), r = 0.5 * (b - a);
  double sum = 0;
  for (int i = 1; i <= reference_gauss_points; ++i) sum += w(i) * f(m + r * x(i));
  return r * sum;
}

/// An independent area of a face on a B-spline surface (non-periodic, knots on [0, 1]²): Green's
/// theorem, area = ∮ F(u, v) dv with F(u, v) = ∫_0^u |S_u × S_v|(s, v) ds (BRepGProp's form),
/// nothing adaptive: F split at the surface's u-knots, the boundary at each pcurve's knots and at
/// its crossings of the surface's knot lines (found by crossings_by_scan), so that every piece
/// has a smooth integrand.
double green_area(const TopoDS_Face& face) {
  TopLoc_Location loc;
  const auto s = Handle(Geom_BSplineSurface)::DownCast(BRep_Tool::Surface(face, loc));
  std::vector<double> uk, vk;  // all knots, ends included
  for (int i = 1; i <= s->NbUKnots(); ++i) uk.push_back(s->UKnot(i));
  for (int i = 1; i <= s->NbVKnots(); ++i) vk.push_back(s->VKnot(i));
  auto jacobian = [&](double u, double v) {
    gp_Pnt p;
    gp_Vec su, sv;
    s->D1(u, v, p, su, sv);
    return su.Crossed(sv).Magnitude();
  };
  auto f_of = [&](double u, double v) {
    double out = 0;
    for (std::size_t i = 0; i + 1 < uk.size() && uk[i] < u; ++i)
      out += gauss(uk[i], std::min(u, uk[i + 1]), [&](double x) { return jacobian(x, v); });
    return out;
  };
  double area = 0;
  for (TopExp_Explorer x(face, TopAbs_EDGE); x.More(); x.Next()) {
    const TopoDS_Edge e = TopoDS::Edge(x.Current());
    double t0 = 0, t1 = 0;
    const Handle(Geom2d_Curve) c = BRep_Tool::CurveOnSurface(e, face, t0, t1);
    std::vector<double> cuts{t0, t1};
    if (auto b = Handle(Geom2d_BSplineCurve)::DownCast(c))
      for (int i = 1; i <= b->NbKnots(); ++i) cuts.push_back(std::clamp(b->Knot(i), t0, t1));
    for (int coord = 1; coord <= 2; ++coord)
      for (double k : coord == 1 ? uk : vk)
        for (double t : crossings_by_scan(*c, t0, t1, coord, k)) cuts.push_back(t);
    std::sort(cuts.begin(), cuts.end());
    double edge = 0;
    for (std::size_t i = 0; i + 1 < cuts.size(); ++i)
      if (cuts[i + 1] > cuts[i])
        edge += gauss(cuts[i], cuts[i + 1], [&](double t) {
          gp_Pnt2d p;
          gp_Vec2d d;
          c->D1(t, p, d);
          return f_of(p.X(), p.Y()) * d.Y();
        });
    area += e.Orientation() == TopAbs_REVERSED ? -edge : edge;
  }
  return face.Orientation() == TopAbs_REVERSED ? -area : area;
}

/// The refined adaptive figure against the independent quadrature, relative to the face: what
/// BRepGProp resolves at the requested eps (measured on this face: 1.9e-10 at eps 1e-10, 3.8e-12
/// at 1e-14), with a factor of five. The plain figure stays 7.8e-8 off at both.
double refined_area_bound_rel(double eps) { return 5 * std::max(2 * eps, 1e-12); }
/// What the plain figure misses on this face at any eps (OCCT's limit), far beyond the check's 1e-10.
constexpr double plain_area_miss_rel = 1e-8;
/// A refined pcurve keeps its points: knot insertion moves them by rounding only (1e-15 on [0, 1]²).
constexpr double refined_point_bound = 1e-15;

// Given the face with a hole whose pcurve crosses the knot lines of its C1 surface inside its
// spans, on which BRepGProp's adaptive area is off by 7.8e-8 at every eps, When check_mark's
// measurement copy (knot_line_refined) is integrated instead, Then it agrees with an independent
// quadrature to what the eps asks (1e-9 at 1e-10, 1e-11 at 1e-14), and the caller's face is left
// as it was.
TEST(BrepAreaDrift, RefinedPcurvesLetTheAdaptiveAreaConverge) {
  const FaceWithHole f = face_with_hole(wavy_patch(4));
  const int hole_knots = f.hole_pcurve->NbKnots();
  const double exact = green_area(f.face);
  const double plain = area(f.face);
  const TopoDS_Face copy = brep::knot_line_refined(f.face);
  ASSERT_FALSE(copy.IsSame(f.face)) << "the hole's pcurve crosses knot lines: a copy was due";
  for (double eps : {1e-10, 1e-14}) {
    const double p = area(f.face, eps), r = area(copy, eps);
    std::printf("[area drift] independent %.17g; BRepGProp eps %g: plain %+.3g, refined %+.3g (relative)\n", exact, eps,
                (p - exact) / exact, (r - exact) / exact);
    EXPECT_GT(std::abs(p - exact), plain_area_miss_rel * exact) << "eps " << eps << ": OCCT's limit no longer shows on this face";
    EXPECT_LE(std::abs(r - exact), refined_area_bound_rel(eps) * exact) << "eps " << eps;
  }
  // The caller's face: the same pcurve object, not refined.
  double t0 = 0, t1 = 0;
  EXPECT_EQ(BRep_Tool::CurveOnSurface(f.hole, f.face, t0, t1).get(), f.hole_pcurve.get());
  EXPECT_EQ(f.hole_pcurve->NbKnots(), hole_knots);
  EXPECT_EQ(area(f.face), plain);
}

// Given the face's surface (knot lines u, v = 1/4, 1/2, 3/4) and pcurves of the three kinds BRepGProp
// cuts differently (a cubic B-spline, a line, a rational Bézier), When they are refined, Then each
// gets one knot per crossing (the test's own scan finds the same parameters), the new knots lie on
// the knot lines, and every point is where it was to 1e-15.
TEST(BrepAreaDrift, RefinementAddsAKnotPerCrossingAndKeepsThePoints) {
  const Handle(Geom_BSplineSurface) s = wavy_patch(4);
  const FaceWithHole f = face_with_hole(s);
  TColgp_Array1OfPnt2d bezier_poles(1, 4);
  bezier_poles(1) = {0.1, 0.9}, bezier_poles(2) = {0.4, -0.2}, bezier_poles(3) = {0.7, 1.3}, bezier_poles(4) = {0.95, 0.05};
  TColStd_Array1OfReal bezier_weights(1, 4);
  bezier_weights(1) = 1, bezier_weights(2) = 2, bezier_weights(3) = 0.5, bezier_weights(4) = 1;
  struct Case {
    const char* name;
    Handle(Geom2d_Curve) curve;
    double first, last;
  };
  const Case cases[] = {
      {"cubic hole pcurve", Handle(Geom2d_Curve)(f.hole_pcurve), f.hole_pcurve->FirstParameter(), f.hole_pcurve->LastParameter()},
      {"line", new Geom2d_Line(gp_Pnt2d(0.05, 0.12), gp_Dir2d(0.8, 0.6)), 0.1, 1.1},
      {"rational Bezier", new Geom2d_BezierCurve(bezier_poles, bezier_weights), 0.0, 1.0},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.name);
    std::vector<double> expected;
    for (int coord = 1; coord <= 2; ++coord)
      for (int i = 1; i < 4; ++i)
        for (double t : crossings_by_scan(*c.curve, c.first, c.last, coord, i / 4.0)) expected.push_back(t);
    std::sort(expected.begin(), expected.end());
    ASSERT_FALSE(expected.empty());
    const Handle(Geom2d_BSplineCurve) r = brep::refined_at_knot_lines(c.curve, c.first, c.last, *s);
    ASSERT_FALSE(r.IsNull());
    const std::vector<double> found = brep::knot_line_crossings(*r, c.first, c.last, *s);
    EXPECT_TRUE(found.empty()) << "a refined pcurve has nothing left to cut";
    std::vector<double> inserted;  // the knots of r inside (first, last) that are not knots of the input
    const auto input = Handle(Geom2d_BSplineCurve)::DownCast(c.curve);
    for (int i = 1; i <= r->NbKnots(); ++i) {
      const double k = r->Knot(i);
      if (k <= c.first || k >= c.last) continue;
      bool old = false;
      if (input)
        for (int j = 1; j <= input->NbKnots(); ++j) old = old || input->Knot(j) == k;
      if (!old) inserted.push_back(k);
    }
    ASSERT_EQ(inserted.size(), expected.size());
    for (std::size_t i = 0; i < inserted.size(); ++i) {
      EXPECT_NEAR(inserted[i], expected[i], 1e-12 * (c.last - c.first));
      const gp_Pnt2d p = r->Value(inserted[i]);
      double to_line = 1;
      for (int k = 1; k < 4; ++k) to_line = std::min({to_line, std::abs(p.X() - k / 4.0), std::abs(p.Y() - k / 4.0)});
      EXPECT_LE(to_line, 1e-15) << "knot " << inserted[i];
    }
    double deviation = 0;
    constexpr int samples = 10001;
    for (int i = 0; i < samples; ++i) {
      const double t = c.first + (c.last - c.first) * i / (samples - 1);
      deviation = std::max(deviation, r->Value(t).Distance(c.curve->Value(t)));
    }
    std::printf("[area drift] %s: %zu knots inserted, max point deviation %.2g\n", c.name, inserted.size(), deviation);
    EXPECT_LE(deviation, refined_point_bound);
  }
}

// Given the same face marked with seeded random symbols, When check_mark compares it with its
// cover, Then area and volume agree to 1e-10 (both sides integrate refined copies).
TEST(BrepAreaDrift, CheckMarkAgreesOnTheFaceWhereBRepGPropMisses) {
  const FaceWithHole f = face_with_hole(wavy_patch(4));
  auto sv = survey(f.face);
  ASSERT_TRUE(sv) << sv.error().message;
  ASSERT_GE(sv->slots(), 1u);
  constexpr std::uint32_t seed = 3;
  std::printf("seed %u\n", seed);
  std::mt19937 rng(seed);
  const OffsetCode code;
  std::vector<std::uint32_t> symbols(sv->slots());
  for (auto& x : symbols) x = std::uint32_t(rng() % (1u << code.bits));
  auto stego = deep_copy(f.face);
  ASSERT_TRUE(stego);
  auto report = embed(*stego, symbols, code);
  ASSERT_TRUE(report) << report.error().message;
  auto check = check_mark(f.face, *stego);
  ASSERT_TRUE(check) << check.error().message;
  std::printf("[area drift] check_mark: %s\n", check->summary().c_str());
  EXPECT_LE(check->area_drift_rel, 1e-10);
  EXPECT_TRUE(check->passed()) << check->summary();
}

// Given a B-spline tube whose seam crosses knot lines (v-knots inserted), as a FORWARD and as a
// REVERSED face, When the measurement copy is made, Then both seam pcurves keep their sides: the
// copy is valid and has the face's area (a swap turned the area of a reversed seam face negative:
// occt__trj3_s1-id-203 read back from a marked file, face 42).
TEST(BrepAreaDrift, RefinedSeamKeepsItsSidesOnAReversedFace) {
  TopLoc_Location loc;
  const TopoDS_Face tube = TopoDS::Face(closed_surface_face());
  Handle(Geom_BSplineSurface) s = Handle(Geom_BSplineSurface)::DownCast(BRep_Tool::Surface(tube, loc)->Copy());
  ASSERT_FALSE(s.IsNull());
  for (double v : {5.0, 10.0, 15.0}) s->InsertVKnot(v, 1, 0.0);
  double u1 = 0, u2 = 0, v1 = 0, v2 = 0;
  s->Bounds(u1, u2, v1, v2);
  const TopoDS_Face face = BRepBuilderAPI_MakeFace(s, u1, u2, v1, v2, 1e-7).Face();
  for (const TopAbs_Orientation o : {TopAbs_FORWARD, TopAbs_REVERSED}) {
    const TopoDS_Face f = TopoDS::Face(face.Oriented(o));
    const TopoDS_Face copy = brep::knot_line_refined(f);
    ASSERT_FALSE(copy.IsSame(f)) << "the seam crosses the v-knot lines: a copy was due";
    EXPECT_TRUE(BRepCheck_Analyzer(copy).IsValid()) << "orientation " << int(o);
    EXPECT_NEAR(area(copy), area(f), 1e-9 * area(f)) << "orientation " << int(o);
  }
}

}  // namespace
}  // namespace knotmark::test
