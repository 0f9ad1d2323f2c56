// What the canonical slot order is keyed by (lib/src/brep/slot_order.cpp): Given faces built in
// the test, When measured, Then area, centre and surface kind are the face's own, and a located
// copy measures the same area at the moved centre; keys are rounded to whole quanta.
#include <gtest/gtest.h>

#include <BRepPrimAPI_MakeBox.hxx>
#include <BRepPrimAPI_MakeCylinder.hxx>
#include <GeomAbs_SurfaceType.hxx>
#include <TopExp.hxx>
#include <TopTools_IndexedMapOfShape.hxx>
#include <TopoDS.hxx>
#include <gp_Trsf.hxx>

#include "brep/candidates.h"

namespace knotmark::brep {
namespace {

TEST(SlotOrder, QuantizedRoundsToTheNearestWholeQuantum) {
  EXPECT_EQ(quantized(0.0, 1e-6), 0);
  EXPECT_EQ(quantized(2.4e-6, 1e-6), 2);
  EXPECT_EQ(quantized(2.6e-6, 1e-6), 3);
  EXPECT_EQ(quantized(-2.6e-6, 1e-6), -3);
  // Float noise far below the quantum does not change the key.
  EXPECT_EQ(quantized(12.5 + 1e-13, 1e-6), quantized(12.5 - 1e-13, 1e-6));
}

TEST(SlotOrder, BoxFacesMeasureTheirAreaCentreAndPlaneKind) {
  // Given a 10 × 20 × 30 box at the origin.
  TopTools_IndexedMapOfShape faces;
  TopExp::MapShapes(BRepPrimAPI_MakeBox(10, 20, 30).Shape(), TopAbs_FACE, faces);
  ASSERT_EQ(faces.Extent(), 6);
  double total = 0;
  for (int i = 1; i <= faces.Extent(); ++i) {
    const FaceMeasure m = face_measure(TopoDS::Face(faces(i)));
    EXPECT_EQ(m.kind, std::int64_t(GeomAbs_Plane));
    total += m.area;
    // Each face's centre is the centre of its rectangle: on the box's surface, mid-way on the others.
    const int on_bounds = (std::abs(m.centre.X() - 5) > 1e-9) + (std::abs(m.centre.Y() - 10) > 1e-9) +
                          (std::abs(m.centre.Z() - 15) > 1e-9);
    EXPECT_EQ(on_bounds, 1) << i;
  }
  EXPECT_NEAR(total, 2 * (10 * 20 + 20 * 30 + 10 * 30), 1e-9);
}

TEST(SlotOrder, ALocatedFaceMeasuresTheSameAreaAtItsMovedCentre) {
  // Given a cylinder's lateral face, and the same face moved by a translation.
  TopTools_IndexedMapOfShape faces;
  TopExp::MapShapes(BRepPrimAPI_MakeCylinder(2.0, 5.0).Shape(), TopAbs_FACE, faces);
  TopoDS_Face lateral;
  for (int i = 1; i <= faces.Extent(); ++i)
    if (face_measure(TopoDS::Face(faces(i))).kind == std::int64_t(GeomAbs_Cylinder)) lateral = TopoDS::Face(faces(i));
  ASSERT_FALSE(lateral.IsNull());
  gp_Trsf t;
  t.SetTranslation(gp_Vec(100, -50, 7));
  const FaceMeasure here = face_measure(lateral);
  const FaceMeasure there = face_measure(TopoDS::Face(lateral.Moved(TopLoc_Location(t))));
  EXPECT_NEAR(here.area, 2 * M_PI * 2.0 * 5.0, 1e-9);
  EXPECT_NEAR(there.area, here.area, 1e-9);
  EXPECT_EQ(there.kind, here.kind);
  EXPECT_NEAR(there.centre.Distance(here.centre.Translated(gp_Vec(100, -50, 7))), 0.0, 1e-9);
  EXPECT_NEAR(here.centre.Z(), 2.5, 1e-9);
}

}  // namespace
}  // namespace knotmark::brep
