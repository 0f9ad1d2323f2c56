#pragma once
// Internal: the faces that OCCT's STEP reader heals into another topology in a marked file than
// in its cover. The reader's shape healing (ShapeFix_Wire, run by the FixShape operator
// of its read sequence) closes a small 2-D gap at a wire corner, or inserts a (degenerated) edge
// there, by comparing the gap with the surface's resolution, a bound from its poles, knots and
// weights: the mark changes both, not the shape, so the decision can flip. The gap is the file's
// own, before healing; the healed cover in memory no longer has it, so the comparison is made on
// OCCT's read of the marked text (docs/pipeline.md, "Known limits").

#include <vector>

#include <TopoDS_Shape.hxx>

#include "brep/embed_model.h"

namespace knotmark::brep {

/// The faces of `marked` (an in-memory mark of `cover`, the same topology) whose edge count in
/// `reread`, OCCT's read of the marked file, differs from the cover's, paired by TopExp face
/// index, each blamed (kind reread) on the primitives of `model` that changed it. When the face
/// counts differ no face can be paired: every changed face of `marked` is blamed.
/// \pre `model` is the model marked on `marked`. Errors: none (OCCT failures propagate).
std::vector<FaceBlame> reread_topology_blame(const TopoDS_Shape& cover, const TopoDS_Shape& marked,
                                             const TopoDS_Shape& reread, const Model& model);

}  // namespace knotmark::brep
