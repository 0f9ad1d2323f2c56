// Where an assembly suspect's instances lie in the cover, learned from the instances that the
// net matcher paired (instance_frames.h).
#include "brep/instance_frames.h"

#include <algorithm>
#include <cmath>
#include <vector>

namespace knotmark::brep {

namespace {

/// How far two placements' entries may differ and be the same location: rotation entries of 1,
/// translations as a fraction of the model size (a location re-read from 17-digit reals is
/// exact to ~1e-15, far inside the net matching tolerance).
constexpr double same_place_rel = 1e-7;

bool same_place(const Placement& a, const Placement& b, double size) {
  for (std::size_t k = 0; k < a.size(); ++k)
    if (std::abs(a[k] - b[k]) > (k % 4 == 3 ? same_place_rel * size : same_place_rel)) return false;
  return true;
}

/// `t` as a row-major 3×4 matrix (scale · rotation | shift), the inverse of brep::similarity_of.
Placement placement_of(const brep::Similarity& t) {
  Placement m{};
  for (std::size_t r = 0; r < 3; ++r) {
    for (std::size_t c = 0; c < 3; ++c) m[4 * r + c] = t.scale * t.rotation[r][c];
    m[4 * r + 3] = t.shift[r];
  }
  return m;
}

}  // namespace

InstanceFrames frames_of(const CoverRecord& record, const brep::StegoNets& nets,
                         const std::vector<brep::InstancePair>& pairs, const std::optional<brep::Similarity>& registration) {
  InstanceFrames f;
  if (registration) f.to_cover = registration->inverse();
  const double size = record.model_size > 0 ? record.model_size : 1.0;
  std::vector<Placement> conflicting;
  std::size_t kept = 0, moved_location = 0;  // pairs with L' = L_i, and with T⁻¹ · L' = L_i
  for (const brep::InstancePair& p : pairs) {
    if (p.primitive >= record.primitives.size() || p.instance >= record.primitives[p.primitive].instances.size()) continue;
    if (p.stego_index >= nets.placements.size() || p.placement >= nets.placements[p.stego_index].size()) continue;
    const Placement& at = nets.placements[p.stego_index][p.placement];
    const Placement& cover = record.primitives[p.primitive].instances[p.instance];
    kept += same_place(at, cover, size);
    moved_location += same_place(placement_of(brep::compose(f.to_cover, brep::similarity_of(at))), cover, size);
    if (std::find(conflicting.begin(), conflicting.end(), at) != conflicting.end()) continue;
    auto known = std::find_if(f.cover_of.begin(), f.cover_of.end(), [&](const auto& e) { return e.first == at; });
    if (known == f.cover_of.end()) {
      f.cover_of.emplace_back(at, cover);
    } else if (!same_place(known->second, cover, size)) {
      conflicting.push_back(at);
      f.cover_of.erase(known);
    }
  }
  f.geometry_moved = kept >= moved_location;
  return f;
}

}  // namespace knotmark::brep
