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
// And OCCT's own limit behind occt__trj3_s1-id-203 (not ours, not fixed): BRepGProp's adaptive
// area of a face changes when a pcurve is refined exactly, if it crosses knot lines of a C1 surface.
#include <gtest/gtest.h>

#include <BRepBuilderAPI_MakeEdge.hxx>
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
#include <Geom_BSplineSurface.hxx>
#include <TColStd_Array1OfInteger.hxx>
#include <TColStd_Array1OfReal.hxx>
#include <TColgp_Array1OfPnt2d.hxx>
#include <TColgp_Array2OfPnt.hxx>
#include <TColgp_HArray1OfPnt2d.hxx>
#include <TopExp.hxx>
#include <TopTools_IndexedMapOfShape.hxx>
#include <TopoDS.hxx>

#include <cmath>
#include <vector>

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

double area(const TopoDS_Face& f) {
  BRepGProp_Face bf(f);
  BRepGProp_Domain bd(f);
  BRepGProp_Sinert g;
  g.Perform(bf, bd, 1e-10);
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
  constexpr int samples = 2000;
  // The cuts are the lines of the 4-span surface on both surfaces, so the control (1 span)
  // gets the same refinement on a smooth integrand.
  for (int i = 1; i < 4; ++i) {
    const double k = i / 4.0;
    for (int along_v = 0; along_v < 2; ++along_v) {
      auto side = [&](double t) {
        const gp_Pnt2d p = f.hole_pcurve->Value(t);
        return (along_v ? p.Y() : p.X()) - k;
      };
      for (int q = 1; q <= samples; ++q) {
        double lo = t0 + (t1 - t0) * (q - 1) / samples, hi = t0 + (t1 - t0) * q / samples;
        if ((side(lo) < 0) == (side(hi) < 0)) continue;
        const bool below = side(lo) < 0;
        for (int b = 0; b < 60; ++b) {
          const double mid = 0.5 * (lo + hi);
          ((side(mid) < 0) == below ? lo : hi) = mid;
        }
        refined->InsertKnot(0.5 * (lo + hi), 1, 0.0);
      }
    }
  }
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

}  // namespace
}  // namespace knotmark::test
