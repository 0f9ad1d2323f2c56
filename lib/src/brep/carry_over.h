#pragma once
// Internal: a model carried over from a shape onto a deep copy of it, so that a re-mark after a
// failed attempt starts from a copy taken before it instead of reading and surveying again.

#include <TopoDS_Shape.hxx>

#include <optional>

#include "brep/model.h"

namespace knotmark::brep {

/// `from`'s model carried over to `to`, a deep copy of `from` (BinTools keeps every sub-shape,
/// its order and the sharing): each face, edge and edge use becomes the sub-shape at the same place
/// of `to`, each surface and curve handle the copy's. Nullopt when the copy does not correspond.
/// Throws Standard_Failure (callers are guarded).
std::optional<Model> carried_over(const Model& model, const TopoDS_Shape& from, const TopoDS_Shape& to);

}  // namespace knotmark::brep
