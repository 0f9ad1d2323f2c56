#pragma once
// Internal to verify's comparison: the suspect's B-spline nets against every net of the cover,
// slotted or not, with the verdict of each slotted primitive (compare_nets.cpp).

#include <cstddef>
#include <optional>
#include <vector>

#include "brep/instance_frames.h"
#include "brep/model.h"
#include "brep/similarity.h"
#include "knotmark/knotmark.h"

namespace knotmark::brep {

/// A primitive is as good as its worst slot.
enum class PrimitiveVerdict { identical, reparameterized, modified, missing };

/// How far a registration may move the cover's anchors and still be no motion: the net matching's
/// tolerance.
inline constexpr double no_motion_rel = brep::net_match_tolerance_rel;

/// `record` with its unmarked nets (record format 3) appended as primitives without slots, so
/// that verify's matcher pairs them like the slotted ones.
CoverRecord with_unmarked_nets(const CoverRecord& record);

/// The suspect's nets against every net of the cover: missing and added nets counted in `out`,
/// `verdicts` (one per slotted primitive) revised, the matcher's `registration` and an assembly's
/// `frames` given; `choice` of `*choices` equally good registrations. Throws Standard_Failure.
void compare_unmarked_nets(const CoverRecord& record, const brep::StegoNets& nets, const OffsetCode& code,
                           std::size_t choice, std::size_t* choices, std::vector<PrimitiveVerdict>& verdicts,
                           GeometryComparison& out, std::optional<brep::Similarity>& registration,
                           std::optional<InstanceFrames>& frames);

}  // namespace knotmark::brep
