#pragma once
// Internal: verify's geometry comparison of a suspect shape with its cover's record
// (knotmark.h, compare_geometry), which step/verify.cpp calls with what it read from the file.

#include <TopoDS_Shape.hxx>

#include <vector>

#include "brep/compare_faces.h"
#include "knotmark/knotmark.h"

namespace knotmark::brep {

/// The suspect's nets and faces against `record`, its slotted primitives judged by `evidence`
/// (read_slots: one per record slot) and read under `code`; `entity_of` names the suspect's faces.
/// Errors: an OCCT failure while listing or comparing the suspect's geometry.
Result<GeometryComparison> compare_geometry(const CoverRecord& record, const TopoDS_Shape& suspect,
                                            const std::vector<SlotEvidence>& evidence, const OffsetCode& code,
                                            const FaceEntity& entity_of);

}  // namespace knotmark::brep
