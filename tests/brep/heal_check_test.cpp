// reread_topology_blame (lib/src/brep/heal_check.h): the faces that OCCT's read of a marked file
// heals into another topology than the cover's, paired by face index, blamed on the primitives
// that changed them. Shapes built here: planar polygon faces, a "re-read" in which one face gained
// an edge (as OCCT's healing inserts a degenerated or lacking edge at a corner).
#include <gtest/gtest.h>

#include <BRepBuilderAPI_MakeFace.hxx>
#include <BRepBuilderAPI_MakePolygon.hxx>
#include <BRepBuilderAPI_Copy.hxx>
#include <BRep_Builder.hxx>
#include <TopExp.hxx>
#include <TopTools_IndexedMapOfShape.hxx>
#include <TopoDS.hxx>
#include <TopoDS_Compound.hxx>

#include <vector>

#include "brep/heal_check.h"

namespace knotmark {
namespace {

/// A planar face bounded by the polygon through `corners` (closed).
TopoDS_Face polygon_face(const std::vector<gp_Pnt>& corners) {
  BRepBuilderAPI_MakePolygon polygon;
  for (const gp_Pnt& p : corners) polygon.Add(p);
  polygon.Close();
  return BRepBuilderAPI_MakeFace(polygon.Wire(), Standard_True).Face();
}

TopoDS_Shape compound_of(const std::vector<TopoDS_Face>& faces) {
  TopoDS_Compound out;
  BRep_Builder b;
  b.MakeCompound(out);
  for (const TopoDS_Face& f : faces) b.Add(out, f);
  return out;
}

// Two unit squares side by side (x in [0,1] and [2,3]); in the re-read, the first has one more
// corner, on its lower side: 5 edges instead of 4.
const std::vector<gp_Pnt> square_a = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}};
const std::vector<gp_Pnt> square_a_split = {{0, 0, 0}, {0.5, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}};
const std::vector<gp_Pnt> square_b = {{2, 0, 0}, {3, 0, 0}, {3, 1, 0}, {2, 1, 0}};

struct Given {
  TopoDS_Shape cover, marked;
  brep::Model model;  // primitive 0 on the first face, 1 on the second, 2 on an edge of the second
};

Given two_marked_faces() {
  Given g;
  g.cover = compound_of({polygon_face(square_a), polygon_face(square_b)});
  g.marked = BRepBuilderAPI_Copy(g.cover).Shape();
  TopTools_IndexedMapOfShape faces;
  TopExp::MapShapes(g.marked, TopAbs_FACE, faces);
  for (int k = 1; k <= 2; ++k) {
    brep::Primitive p;
    p.faces.push_back(TopoDS::Face(faces(k)));
    g.model.primitives.push_back(p);
  }
  TopTools_IndexedMapOfShape edges;
  TopExp::MapShapes(faces(2), TopAbs_EDGE, edges);
  brep::Primitive curve;
  curve.kind = PrimitiveKind::curve;
  curve.edges.push_back(TopoDS::Edge(edges(1)));
  g.model.primitives.push_back(curve);
  return g;
}

TEST(HealCheck, AReReadWithTheCoversTopologyBlamesNothing) {
  const Given g = two_marked_faces();
  const TopoDS_Shape reread = compound_of({polygon_face(square_a), polygon_face(square_b)});
  EXPECT_TRUE(brep::reread_topology_blame(g.cover, g.marked, reread, g.model).empty());
}

TEST(HealCheck, AFaceThatGainedAnEdgeIsBlamedOnItsPrimitivesOnly) {
  const Given g = two_marked_faces();
  const TopoDS_Shape reread = compound_of({polygon_face(square_a_split), polygon_face(square_b)});
  const auto blame = brep::reread_topology_blame(g.cover, g.marked, reread, g.model);
  ASSERT_EQ(blame.size(), 1u);
  EXPECT_EQ(blame[0].kind, brep::FaceBlame::Kind::reread);
  EXPECT_EQ(blame[0].face, 1);
  EXPECT_EQ(blame[0].primitives, std::vector<std::size_t>{0});
  EXPECT_NE(blame[0].why.find("4 -> 5 edges"), std::string::npos) << blame[0].why;
}

TEST(HealCheck, AFaceIsBlamedOnTheCurvesOfItsEdgesToo) {
  const Given g = two_marked_faces();
  std::vector<gp_Pnt> b_split = square_b;
  b_split.insert(b_split.begin() + 1, gp_Pnt(2.5, 0, 0));
  const TopoDS_Shape reread = compound_of({polygon_face(square_a), polygon_face(b_split)});
  const auto blame = brep::reread_topology_blame(g.cover, g.marked, reread, g.model);
  ASSERT_EQ(blame.size(), 1u);
  EXPECT_EQ(blame[0].face, 2);
  EXPECT_EQ(blame[0].primitives, (std::vector<std::size_t>{1, 2}));
}

TEST(HealCheck, AnUnmarkedFaceIsNotBlamed) {
  Given g = two_marked_faces();
  g.model.primitives.erase(g.model.primitives.begin());  // the first face carries no primitive
  const TopoDS_Shape reread = compound_of({polygon_face(square_a_split), polygon_face(square_b)});
  EXPECT_TRUE(brep::reread_topology_blame(g.cover, g.marked, reread, g.model).empty());
}

TEST(HealCheck, WhenTheFaceCountsDifferEveryMarkedFaceIsBlamed) {
  const Given g = two_marked_faces();
  const TopoDS_Shape reread = compound_of({polygon_face(square_a)});
  const auto blame = brep::reread_topology_blame(g.cover, g.marked, reread, g.model);
  ASSERT_EQ(blame.size(), 2u);
  EXPECT_NE(blame[0].why.find("2 -> 1 faces"), std::string::npos) << blame[0].why;
}

}  // namespace
}  // namespace knotmark
