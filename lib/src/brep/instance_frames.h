#pragma once
// Internal to verify's comparison: the frame in which each instance of an assembly suspect is
// compared with the cover's part (compare_nets.cpp, compare_faces.cpp).

#include <array>
#include <optional>
#include <utility>
#include <vector>

#include "brep/model.h"
#include "brep/similarity.h"
#include "knotmark/record.h"

namespace knotmark::brep {

using Placement = std::array<double, 12>;

/// Where the suspect's assembly instances lie in the cover. A suspect net or face placed at L' in
/// the suspect's model is L_i · g in the cover's model (T the registration, cover → suspect), so
/// its own geometry g' is seen in the cover's frame of its part as L_i⁻¹ · T⁻¹ · L' · g'. L_i, the
/// cover instance it is, is learned from the instances that brep::match paired in the model's
/// frame; a placement with none learned (a part without a paired net) is taken to be where a
/// moved copy keeps it: L_i = L' (BRepBuilderAPI_Transform and the STEP writer keep an instance's
/// location and move its geometry by L⁻¹·T·L), unless the learned ones say that the suspect's
/// part geometry is the cover's (the motion went into the locations, L' = T · L_i).
struct InstanceFrames {
  brep::Similarity to_cover;  ///< T⁻¹ (identity without registration)
  std::vector<std::pair<Placement, Placement>> cover_of;  ///< suspect placement -> cover location
  bool geometry_moved = true;  ///< for placements with none learned: L_i = L' (else L' = T · L_i)

  brep::Similarity to_part(const Placement& at) const {
    const brep::Similarity model = brep::compose(to_cover, brep::similarity_of(at));  // T⁻¹ · L'
    for (const auto& [suspect, cover] : cover_of)
      if (suspect == at) return brep::compose(brep::similarity_of(cover).inverse(), model);
    return geometry_moved ? brep::compose(brep::similarity_of(at).inverse(), model) : brep::Similarity{};
  }
};

/// The frames of an assembly suspect from the instances paired by brep::match. A suspect
/// placement that holds two different cover locations (an assembly flattened into one frame, as
/// IGES does) is left to the default.
InstanceFrames frames_of(const CoverRecord& record, const brep::StegoNets& nets,
                         const std::vector<brep::InstancePair>& pairs, const std::optional<brep::Similarity>& registration);

}  // namespace knotmark::brep
