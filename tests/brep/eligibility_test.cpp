// Which directions of a B-spline surface or curve may carry a slot (lib/src/brep/eligibility.cpp):
// Given surfaces and curves built in the test, open, closed, periodic or unclamped, When asked for
// their problem, Then only an open clamped direction has none, and each other one names its reason.
#include <gtest/gtest.h>

#include <GeomAPI_Interpolate.hxx>
#include <Geom_BSplineCurve.hxx>
#include <Geom_BSplineSurface.hxx>
#include <TColStd_Array1OfInteger.hxx>
#include <TColStd_Array1OfReal.hxx>
#include <TColgp_Array1OfPnt.hxx>
#include <TColgp_Array2OfPnt.hxx>
#include <TColgp_HArray1OfPnt.hxx>

#include "brep/candidates.h"

namespace knotmark::brep {
namespace {

/// A clamped bicubic Bézier-like patch (4 × 4 poles, one span each way) over a wavy net; with
/// `close_u` its last u row is its first, so the surface is closed in u and open in v.
Handle(Geom_BSplineSurface) patch(bool close_u) {
  auto net = [](int i, int j) { return gp_Pnt(10.0 * i, 10.0 * j, (i + j) % 2 ? 2.0 : -1.0); };
  TColgp_Array2OfPnt poles(1, 4, 1, 4);
  for (int i = 1; i <= 4; ++i)
    for (int j = 1; j <= 4; ++j) poles(i, j) = close_u && i == 4 ? net(1, j) : net(i, j);
  TColStd_Array1OfReal knots(1, 2);
  knots(1) = 0.0;
  knots(2) = 1.0;
  TColStd_Array1OfInteger mults(1, 2);
  mults.Init(4);
  return new Geom_BSplineSurface(poles, knots, knots, mults, mults, 3, 3);
}

/// A cubic curve through `n` points of a helix-like path, periodic or not.
Handle(Geom_BSplineCurve) interpolated(int n, bool periodic) {
  Handle(TColgp_HArray1OfPnt) points = new TColgp_HArray1OfPnt(1, n);
  for (int i = 1; i <= n; ++i) points->SetValue(i, gp_Pnt(std::cos(i), std::sin(i), 0.3 * i));
  GeomAPI_Interpolate interpolate(points, periodic ? Standard_True : Standard_False, 1e-9);
  interpolate.Perform();
  return interpolate.Curve();
}

TEST(Eligibility, AnOpenClampedSurfaceHasNoProblemInEitherDirection) {
  const Handle(Geom_BSplineSurface) s = patch(false);
  EXPECT_EQ(direction_problem(*s, true), std::nullopt);
  EXPECT_EQ(direction_problem(*s, false), std::nullopt);
}

TEST(Eligibility, CoincidingEndRowsCloseOnlyTheirDirection) {
  const Handle(Geom_BSplineSurface) s = patch(true);
  EXPECT_EQ(direction_problem(*s, true), SkipReason::closed);
  EXPECT_EQ(direction_problem(*s, false), std::nullopt);
}

TEST(Eligibility, APeriodicDirectionIsPeriodicBeforeClosed) {
  Handle(Geom_BSplineSurface) s = patch(true);
  s->SetUPeriodic();
  ASSERT_TRUE(s->IsUPeriodic());
  EXPECT_EQ(direction_problem(*s, true), SkipReason::periodic);
  EXPECT_EQ(direction_problem(*s, false), std::nullopt);
}

TEST(Eligibility, AnUnclampedEndRulesOutItsDirection) {
  // Given a surface whose u knots are uniform with multiplicity 1 (not clamped), v clamped.
  TColgp_Array2OfPnt poles(1, 4, 1, 4);
  for (int i = 1; i <= 4; ++i)
    for (int j = 1; j <= 4; ++j) poles(i, j) = gp_Pnt(i, j, 0.1 * i * j);
  TColStd_Array1OfReal uknots(1, 8), vknots(1, 2);
  for (int k = 1; k <= 8; ++k) uknots(k) = k;
  vknots(1) = 0.0;
  vknots(2) = 1.0;
  TColStd_Array1OfInteger umults(1, 8), vmults(1, 2);
  umults.Init(1);
  vmults.Init(4);
  const Handle(Geom_BSplineSurface) s = new Geom_BSplineSurface(poles, uknots, vknots, umults, vmults, 3, 3);
  EXPECT_EQ(direction_problem(*s, true), SkipReason::unclamped);
  EXPECT_EQ(direction_problem(*s, false), std::nullopt);
}

TEST(Eligibility, CurvesOpenClosedAndPeriodic) {
  EXPECT_EQ(curve_problem(*interpolated(7, false)), std::nullopt);
  EXPECT_EQ(curve_problem(*interpolated(7, true)), SkipReason::periodic);
  // A clamped curve whose ends meet (within closure_tolerance) is closed.
  TColgp_Array1OfPnt poles(1, 4);
  poles(1) = gp_Pnt(0, 0, 0);
  poles(2) = gp_Pnt(10, 0, 0);
  poles(3) = gp_Pnt(10, 10, 0);
  poles(4) = gp_Pnt(0, 0, 0.5 * closure_tolerance);
  TColStd_Array1OfReal knots(1, 2);
  knots(1) = 0.0;
  knots(2) = 1.0;
  TColStd_Array1OfInteger mults(1, 2);
  mults.Init(4);
  EXPECT_EQ(curve_problem(Geom_BSplineCurve(poles, knots, mults, 3)), SkipReason::closed);
  poles(4) = gp_Pnt(0, 0, 10.0);
  EXPECT_EQ(curve_problem(Geom_BSplineCurve(poles, knots, mults, 3)), std::nullopt);
}

}  // namespace
}  // namespace knotmark::brep
