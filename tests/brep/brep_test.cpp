// Given a shape built in code, When it is marked with seeded random symbols, Then every exactness
// figure holds and extraction returns the symbols, in memory and after a 17-digit STEP round trip.
#include <gtest/gtest.h>

#include <BRep_Builder.hxx>
#include <BRep_Tool.hxx>
#include <Geom_BSplineCurve.hxx>
#include <Geom_BSplineSurface.hxx>
#include <TopExp.hxx>
#include <TopTools_IndexedMapOfShape.hxx>
#include <TopoDS.hxx>

#include <random>
#include <stdexcept>

#include "brep_cycle.h"
#include "fixtures.h"
#include "knotmark/brep.h"

namespace knotmark::test {
namespace {

TEST(BrepFixtures, LoftedSolid) {
  const CycleResult r = run_cycle(lofted_solid(), "lofted", 1001);
  EXPECT_GE(r.surface_slots, 8u);  // 4 B-spline side faces, u and v
}

TEST(BrepFixtures, SweptSolid) {
  const CycleResult r = run_cycle(swept_solid(), "swept", 1002);
  EXPECT_GT(r.surface_slots, 0u);
}

TEST(BrepFixtures, TrimmedFaceWithHoles) {
  const CycleResult r = run_cycle(face_with_holes(), "holes", 1003);
  EXPECT_EQ(r.surface_slots, 2u);
}

TEST(BrepFixtures, ClosedSurfaceKeepsItsClosedDirection) {
  const TopoDS_Shape tube = closed_surface_face();
  auto s = survey(tube);
  ASSERT_TRUE(s) << s.error().message;
  // Then u (closed) is skipped with its reason and v (open) is a slot.
  EXPECT_GE(s->skipped_for(SkipReason::closed) + s->skipped_for(SkipReason::periodic), 1u);
  ASSERT_EQ(s->surface_slots, 1u);
  EXPECT_EQ(s->record.slots.front().kind, SlotKind::surface_v);
  const CycleResult r = run_cycle(tube, "tube", 1004);
  EXPECT_GE(r.pcurves_rewritten, 1u);  // the seam's two pcurves, among others
}

TEST(BrepFixtures, AssemblyMarksEachTShapeOnce) {
  auto part = survey(lofted_solid());
  ASSERT_TRUE(part);
  const TopoDS_Shape assembly = assembly_of_three();
  auto whole = survey(assembly);
  ASSERT_TRUE(whole);
  // Then the record counts the shared part's slots once.
  EXPECT_EQ(whole->slots(), part->slots());
  EXPECT_EQ(whole->record.primitives.size(), part->record.primitives.size());
  run_cycle(assembly, "assembly", 1005);
}

TEST(BrepFixtures, TwoFacesOnOneSurface) {
  auto s = survey(two_faces_one_surface());
  ASSERT_TRUE(s);
  EXPECT_EQ(s->surface_slots, 2u);  // one surface handle, u and v
  run_cycle(two_faces_one_surface(), "twofaces", 1006);
}

TEST(BrepMatching, SwappedAndReversedSurfacesStillRead) {
  // Given a marked loft, When every stego surface has u and v exchanged and u reversed (the same
  // point set, another parameterization), Then every slot still reads its symbol.
  TopoDS_Shape shape = lofted_solid();
  auto record = make_record(shape);
  ASSERT_TRUE(record);
  const std::uint32_t seed = 1100;
  SCOPED_TRACE("seed " + std::to_string(seed));
  std::mt19937 rng(seed);
  const OffsetCode code;
  std::vector<std::uint32_t> symbols(record->slots.size());
  for (auto& s : symbols) s = std::uniform_int_distribution<std::uint32_t>(0, (1u << code.bits) - 1)(rng);
  ASSERT_TRUE(embed(shape, symbols, code));
  TopTools_IndexedMapOfShape faces;
  TopExp::MapShapes(shape, TopAbs_FACE, faces);
  int changed = 0;
  for (int i = 1; i <= faces.Extent(); ++i) {
    TopLoc_Location loc;
    auto s = Handle(Geom_BSplineSurface)::DownCast(BRep_Tool::Surface(TopoDS::Face(faces(i)), loc));
    if (s.IsNull()) continue;
    s->ExchangeUV();
    s->UReverse();
    ++changed;
  }
  ASSERT_GT(changed, 0);
  auto readings = extract(*record, shape, code);
  ASSERT_TRUE(readings);
  for (std::size_t i = 0; i < readings->size(); ++i) {
    ASSERT_TRUE((*readings)[i].symbol) << "slot " << i << ": " << to_string((*readings)[i].erasure);
    EXPECT_EQ(*(*readings)[i].symbol, symbols[i]) << "slot " << i;
  }
}

TEST(BrepErrors, NullShapeAndWrongSymbols) {
  TopoDS_Shape null_shape;
  const std::vector<std::uint32_t> none;
  const OffsetCode code;
  auto e = embed(null_shape, none, code);
  ASSERT_FALSE(e);
  EXPECT_EQ(e.error().code, Errc::invalid_argument);

  TopoDS_Shape shape = lofted_solid();
  auto s = survey(shape);
  ASSERT_TRUE(s);
  auto before = make_record(shape);
  ASSERT_TRUE(before);
  std::vector<std::uint32_t> too_few(s->slots() - 1, 3u);
  auto e2 = embed(shape, too_few, code);
  ASSERT_FALSE(e2);
  EXPECT_EQ(e2.error().code, Errc::invalid_argument);
  std::vector<std::uint32_t> too_big(s->slots(), 3u);
  too_big.back() = 1u << code.bits;
  auto e3 = embed(shape, too_big, code);
  ASSERT_FALSE(e3);
  EXPECT_EQ(e3.error().code, Errc::invalid_argument);
  // Then the shape is untouched: every slot still reads "unchanged".
  auto readings = extract(*before, shape, code);
  ASSERT_TRUE(readings);
  for (const SlotReading& r : *readings) EXPECT_EQ(r.erasure, Erasure::unchanged);
}

TEST(BrepErrors, NoBsplineMeansNoCapacity) {
  TopoDS_Shape box = plain_box();
  auto s = survey(box);
  ASSERT_TRUE(s);
  EXPECT_EQ(s->slots(), 0u);
  EXPECT_GT(s->skipped_for(SkipReason::not_bspline), 0u);
  const std::vector<std::uint32_t> none;
  auto e = embed(box, none, OffsetCode{});
  ASSERT_FALSE(e);
  EXPECT_EQ(e.error().code, Errc::no_capacity);
}

/// The lofted solid with the 3D curve of its first B-spline edge moved off its faces: one
/// interior pole shifted by `times` the edge tolerance, normal to the chord (the pcurves stay).
TopoDS_Shape loft_with_edge_moved(double times) {
  TopoDS_Shape shape = lofted_solid();
  TopTools_IndexedMapOfShape edges;
  TopExp::MapShapes(shape, TopAbs_EDGE, edges);
  for (int i = 1; i <= edges.Extent(); ++i) {
    const TopoDS_Edge& e = TopoDS::Edge(edges(i));
    TopLoc_Location loc;
    double f = 0, l = 0;
    const Handle(Geom_Curve) c = BRep_Tool::Curve(e, loc, f, l);
    auto b = Handle(Geom_BSplineCurve)::DownCast(c);
    if (b.IsNull() || b->NbPoles() < 3) continue;
    Handle(Geom_BSplineCurve) moved = Handle(Geom_BSplineCurve)::DownCast(b->Copy());
    const int k = moved->NbPoles() / 2 + 1;
    const gp_Vec chord(moved->StartPoint(), moved->EndPoint());
    gp_Vec normal = chord.Crossed(gp_Vec(0, 0, 1)).Magnitude() > 1e-9 ? chord.Crossed(gp_Vec(0, 0, 1)) : chord.Crossed(gp_Vec(1, 0, 0));
    normal.Normalize();
    moved->SetPole(k, moved->Pole(k).Translated(normal * (times * BRep_Tool::Tolerance(e))));
    BRep_Builder().UpdateEdge(e, moved, loc, BRep_Tool::Tolerance(e));
    return shape;
  }
  throw std::runtime_error("fixture: no B-spline edge with 3 poles");
}

TEST(BrepEligibility, EdgeOffItsFacesIsNotSameParameter) {
  // Given the lofted solid, When one B-spline edge's 3D curve leaves its faces by far more than
  // its tolerance, Then that curve is skipped as not same-parameter (the scan decides, without
  // BRepLib's check); moved by a hundredth of it, it stays a slot.
  auto plain = survey(lofted_solid());
  auto far = survey(loft_with_edge_moved(100.0));
  auto near = survey(loft_with_edge_moved(0.01));
  ASSERT_TRUE(plain && far && near);
  ASSERT_GT(plain->curve_slots, 0u);
  EXPECT_EQ(far->skipped_for(SkipReason::edge_not_same_parameter),
            plain->skipped_for(SkipReason::edge_not_same_parameter) + 1);
  EXPECT_EQ(far->curve_slots + 1, plain->curve_slots);
  EXPECT_EQ(near->skipped_for(SkipReason::edge_not_same_parameter),
            plain->skipped_for(SkipReason::edge_not_same_parameter));
  EXPECT_EQ(near->curve_slots, plain->curve_slots);
}

TEST(BrepOrder, IndependentOfEntityOrder) {
  // Given the same faces in a different compound order, Then the slot order (by fingerprint) is the same.
  const TopoDS_Shape a = two_faces_one_surface();
  auto ra = make_record(a);
  auto rb = make_record(reversed_compound(a));
  ASSERT_TRUE(ra && rb);
  ASSERT_EQ(ra->slots.size(), rb->slots.size());
  for (std::size_t i = 0; i < ra->slots.size(); ++i) {
    EXPECT_EQ(ra->slots[i].kind, rb->slots[i].kind);
    EXPECT_EQ(ra->primitives[ra->slots[i].primitive].fingerprint, rb->primitives[rb->slots[i].primitive].fingerprint);
  }
}

}  // namespace
}  // namespace knotmark::test
