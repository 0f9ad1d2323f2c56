// Area drift of a marked face whose pcurve runs outside the surface's parameter range
// (docs/brep.md, "Area drift of a marked face"; the cornetta face 84 case, built here).
//
// Given a B-spline face whose edge runs just outside u = 1 and ends 2 ulps inside it (OCCT's
// reader computes such pcurves, cornetta), When its surface is marked with every symbol, Then the
// face's UV box (BRepTools::UVBounds, what BRepGProp clamps the boundary to) stays within the
// surface and BRepGProp's area equals the cover's to 1e-10. Before the fix an end point that
// rounded onto u = 1 left that edge's box unclamped (BRepTools::AddUVBounds tests a strict
// straddle) and the area moved by the excursion's 2e-5 of the face.
#include <gtest/gtest.h>

#include <BRepBuilderAPI_MakeEdge.hxx>
#include <BRepBuilderAPI_MakeFace.hxx>
#include <BRepBuilderAPI_MakeWire.hxx>
#include <BRepGProp_Domain.hxx>
#include <BRepGProp_Face.hxx>
#include <BRepGProp_Sinert.hxx>
#include <BRepLib.hxx>
#include <BRepTools.hxx>
#include <Geom2d_BSplineCurve.hxx>
#include <Geom_BSplineSurface.hxx>
#include <TColStd_Array1OfInteger.hxx>
#include <TColStd_Array1OfReal.hxx>
#include <TColgp_Array1OfPnt2d.hxx>
#include <TColgp_Array2OfPnt.hxx>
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

}  // namespace
}  // namespace knotmark::test
