#pragma once
// Internal to verify's comparison: the suspect's faces against the cover's face prints, each
// pair judged by its prints and by the verdict of its surface's slots (compare_faces.cpp).

#include <TopoDS_Face.hxx>
#include <TopoDS_Shape.hxx>

#include <cstdint>
#include <functional>
#include <optional>
#include <vector>

#include "brep/compare_nets.h"
#include "brep/instance_frames.h"
#include "brep/similarity.h"
#include "knotmark/knotmark.h"

namespace knotmark::brep {

/// The STEP entity id of a suspect face's surface (0: unknown), so that brep names faces as the
/// file does without reading it.
using FaceEntity = std::function<std::uint64_t(const TopoDS_Face&)>;

/// The suspect's faces against `record.faces` (set), counted and listed in `out`, a face with slots
/// judged by its primitive's entry in `primitives`; `to_cover` undoes a moved suspect's
/// registration, `frames` compares an assembly per instance. Throws Standard_Failure.
void compare_faces(const TopoDS_Shape& suspect, const FaceEntity& entity_of, const CoverRecord& record,
                   const std::vector<PrimitiveVerdict>& primitives, const std::optional<brep::Similarity>& to_cover,
                   const InstanceFrames* frames, GeometryComparison& out);

}  // namespace knotmark::brep
