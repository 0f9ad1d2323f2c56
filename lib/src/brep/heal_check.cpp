// The faces that OCCT's reader heals otherwise in a marked file (see heal_check.h).
//
// Why a re-read and not an analysis in memory: OCCT 7.6's STEP reader heals each transferred
// shape with ShapeFix_Shape at the file's precision (STEPControl_ActorRead::PrepareUnits:
// uncertainty × length factor; XSTEPResource/STEP, FromSTEP.exec.op FixShape). At a wire corner
// where the file's pcurves leave a 2-D gap, ShapeFix_Wire either closes it or inserts an edge,
// by comparing the gap with max(UResolution, VResolution) of the surface at that precision
// (ShapeAnalysis_Wire::CheckDegenerated / CheckLacking / CheckGap2d). On occt ec_turbine-A (face
// on #5565) the file leaves a gap of about 1e-5 in v; the cover's resolution is 4.9e-5, so the
// read closes it, recomputing both pcurves; the marked surface's is 7.8e-6 and the mapped gap
// 1.9e-5, so the re-read inserts a degenerated edge. ShapeAnalysis_Wire run on the healed faces
// in memory (cover and stego, at the reader's precision) sees gaps of 1e-15 on both sides at
// that corner and predicts nothing, and it flagged another corner that the re-read left alone:
// the gap it decides on exists only in the file's data before healing. Those are the marked
// text's, so the prediction is OCCT's own read of it.
#include "brep/heal_check.h"

#include <TopExp.hxx>
#include <TopTools_IndexedMapOfShape.hxx>

#include <string>

namespace knotmark::brep {
namespace {

/// What healing can change in a face's topology: its wires and edges.
struct FaceTopology {
  int wires = 0, edges = 0;
  bool operator==(const FaceTopology&) const = default;
};

FaceTopology topology_of(const TopoDS_Shape& face) {
  TopTools_IndexedMapOfShape wires, edges;
  TopExp::MapShapes(face, TopAbs_WIRE, wires);
  TopExp::MapShapes(face, TopAbs_EDGE, edges);
  return {wires.Extent(), edges.Extent()};
}

}  // namespace

std::vector<FaceBlame> reread_topology_blame(const TopoDS_Shape& cover, const TopoDS_Shape& marked,
                                             const TopoDS_Shape& reread, const Model& model) {
  TopTools_IndexedMapOfShape f0, f1, f2;
  TopExp::MapShapes(cover, TopAbs_FACE, f0);
  TopExp::MapShapes(marked, TopAbs_FACE, f1);
  TopExp::MapShapes(reread, TopAbs_FACE, f2);
  const PrimitivesOfFaces primitives_of(model);
  const bool paired = f0.Extent() == f1.Extent() && f0.Extent() == f2.Extent();
  std::vector<FaceBlame> out;
  for (int k = 1; k <= f1.Extent(); ++k) {
    const FaceTopology before = k <= f0.Extent() ? topology_of(f0(k)) : FaceTopology{};
    const FaceTopology after = paired ? topology_of(f2(k)) : FaceTopology{-1, -1};
    if (after == before) continue;
    std::vector<std::size_t> primitives = primitives_of(f1(k));
    if (primitives.empty()) continue;  // unmarked: the same text as the cover's
    std::string why = "face " + std::to_string(k) + " healed otherwise when the marked file is read (";
    why += paired ? std::to_string(before.edges) + " -> " + std::to_string(after.edges) + " edges, " +
                        std::to_string(before.wires) + " -> " + std::to_string(after.wires) + " wires)"
                  : std::to_string(f0.Extent()) + " -> " + std::to_string(f2.Extent()) + " faces)";
    out.push_back({FaceBlame::Kind::reread, k, std::move(why), std::move(primitives)});
  }
  return out;
}

}  // namespace knotmark::brep
