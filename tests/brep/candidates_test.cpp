// The nets of a shape by shared handle (lib/src/brep/candidates.cpp): Given shapes built in the
// test, When their candidates are gathered, Then each geometry handle is one candidate holding every
// face on it, other surfaces are placeholders skipped as not_bspline, and every face is in one.
#include <gtest/gtest.h>

#include <BRep_Tool.hxx>
#include <Geom_BSplineSurface.hxx>
#include <TopExp.hxx>
#include <TopTools_IndexedMapOfShape.hxx>
#include <TopoDS.hxx>

#include <set>

#include "brep/candidates.h"
#include "fixtures.h"

namespace knotmark::brep {
namespace {

struct Gathered {
  Candidates candidates;
  std::vector<SkippedPrimitive> skipped;
  int faces = 0;
  std::set<const Standard_Transient*> bspline_handles;  ///< counted here, independently of gather
};

Gathered gather(const TopoDS_Shape& shape) {
  Gathered g;
  TopTools_IndexedMapOfShape faces;
  TopExp::MapShapes(shape, TopAbs_FACE, faces);
  g.faces = faces.Extent();
  for (int i = 1; i <= faces.Extent(); ++i) {
    TopLoc_Location loc;
    const Handle(Geom_Surface) s = unwrap(BRep_Tool::Surface(TopoDS::Face(faces(i)), loc));
    if (s->IsKind(STANDARD_TYPE(Geom_BSplineSurface))) g.bspline_handles.insert(s.get());
  }
  g.candidates = gather_candidates(shape, faces, g.skipped);
  return g;
}

std::size_t faces_in(const Candidates& c) {
  std::size_t n = 0;
  for (const Candidate& s : c.surfaces) n += s.p.faces.size();
  return n;
}

TEST(Candidates, TwoFacesOnOneSurfaceHandleAreOneCandidate) {
  const Gathered g = gather(test::two_faces_one_surface());
  ASSERT_EQ(g.candidates.surfaces.size(), 1u);
  const Candidate& c = g.candidates.surfaces.front();
  EXPECT_EQ(c.p.kind, PrimitiveKind::surface);
  EXPECT_EQ(c.p.faces.size(), 2u);
  EXPECT_TRUE(c.markable());
  EXPECT_TRUE(g.skipped.empty());
  EXPECT_EQ(g.candidates.surface_index.size(), 1u);
}

TEST(Candidates, LoftedSolidHasOneCandidatePerHandleAndPlaceholdersForItsCaps) {
  // Given a loft: 4 B-spline side faces and 2 planar caps.
  const Gathered g = gather(test::lofted_solid());
  ASSERT_EQ(g.faces, 6);
  std::size_t bspline = 0, placeholders = 0;
  for (const Candidate& c : g.candidates.surfaces) (c.p.surface.IsNull() ? placeholders : bspline) += 1;
  EXPECT_EQ(bspline, g.bspline_handles.size());
  EXPECT_EQ(bspline + placeholders, g.candidates.surfaces.size());
  EXPECT_EQ(placeholders, 2u);
  EXPECT_EQ(bspline, 4u);
  EXPECT_EQ(faces_in(g.candidates), 4u);  // placeholders hold no face
  std::size_t not_bspline = 0;
  for (const SkippedPrimitive& s : g.skipped) not_bspline += s.reason == SkipReason::not_bspline;
  EXPECT_EQ(not_bspline, placeholders);
  // Every B-spline edge curve is a candidate once, keyed by its edge TShapes.
  for (const auto& [edge, index] : g.candidates.edge_curve) EXPECT_LT(index, g.candidates.curves.size());
}

TEST(Candidates, AnAssemblyOfOneSharedPartGathersThePartOnce) {
  // Given one lofted solid instanced three times (one TShape), When gathered, Then the candidates
  // are those of one solid: three located occurrences must not become three primitives.
  const Gathered one = gather(test::lofted_solid());
  const Gathered three = gather(test::assembly_of_three());
  EXPECT_EQ(three.faces, 3 * one.faces);
  EXPECT_EQ(three.candidates.surfaces.size(), one.candidates.surfaces.size());
  EXPECT_EQ(three.candidates.curves.size(), one.candidates.curves.size());
  EXPECT_EQ(faces_in(three.candidates), faces_in(one.candidates));
}

}  // namespace
}  // namespace knotmark::brep
