#pragma once
// Internal: the parts of a cover record beyond its slotted primitives, which verify reads to
// judge a suspect's geometry: the nets that carry no slot, and one print per face.

#include <TopoDS_Face.hxx>
#include <TopoDS_Shape.hxx>

#include <vector>

#include "brep/model.h"
#include "knotmark/record.h"

namespace knotmark::brep {

/// Fills record.unmarked_nets: every B-spline net of `shape` that carries no slot (and is no copy
/// of a slotted net), with what verify needs to find it again in a rounded or moved suspect:
/// structure, sample poles, anchor. Throws Standard_Failure (callers are guarded).
void note_unmarked_nets(const TopoDS_Shape& shape, CoverRecord& record);

/// Fills model.survey.record.faces: one print per face TShape of `shape`, with the primitive of
/// `model` that carries its slots. Returns the face of each print (parallel to the record's
/// faces), for the caller to name its file entity. Throws Standard_Failure (callers are guarded).
std::vector<TopoDS_Face> note_face_prints(const TopoDS_Shape& shape, Model& model);

}  // namespace knotmark::brep
