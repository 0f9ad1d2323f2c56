#pragma once
// The text side of a splice mark: which B-spline entities of a file can carry a mark without
// touching anything but their own values and their pcurves, and the rewritten instances for a
// set of maps. Values are computed from each entity's own data in the file, with the same maps
// as the in-memory mark (OCCT may lay out a surface differently in memory: docs/brep.md).
// No OCCT header.

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <unordered_map>
#include <vector>

#include "knotmark/math.h"
#include "knotmark/result.h"
#include "step/bspline_entity.h"
#include "step/part21.h"
#include "step/references.h"
#include "step/splice.h"

namespace knotmark::step {

/// The maps of one marked entity: a surface's u and v, or a curve's u. Empty means identity.
struct EntityMaps {
  std::optional<MobiusMap> u, v;
};

/// Whether entity `id` can be marked by splicing; the reason when not. `knots_u`/`knots_v` are
/// the directions OCCT read (a file entity that does not agree with them is not ours to edit).
Result<void> splice_eligible(const Part21File& file, const References& refs, std::uint64_t id,
                             BsplineKind kind, const KnotVector& knots_u, const KnotVector* knots_v);

/// Whether `id` is a B-spline surface entity with a side collapsed to a point (a first or last
/// pole row or column whose poles coincide) and no PCURVE on it. OCCT's reader then projects every
/// edge onto the surface, and where an edge ends on the collapsed side the parameter it picks
/// depends on the parameterization: a marked file read with an extra degenerated edge on such
/// faces (voron2__x40mm_fan_duct_for_E3D_ChimeraVx6, occt__trj7_b1-ec-214). Neither the surface
/// nor an edge curve on it can be marked then.
bool singular_without_pcurves(const Part21File& file, const References& refs, std::uint64_t id);

/// One rewritten B-spline instance, kept to check the written file against.
struct RewrittenEntity {
  BsplineView original;
  BsplineEdit edit;
};

struct TextMark {
  std::vector<RewrittenEntity> rewritten;  ///< surfaces, curves and pcurve B-splines in place
  std::size_t pcurves_rewritten = 0;
  std::size_t instances_appended = 0;
};

/// Adds to `writer` the rewritten surfaces and curves and every pcurve that depends on them.
/// Errors: internal (a map that cannot be applied to the file's data), parse_error.
Result<TextMark> mark_text(const Part21File& file, const References& refs,
                           const std::map<std::uint64_t, EntityMaps>& surfaces,
                           const std::map<std::uint64_t, MobiusMap>& curves, SpliceWriter& writer);

}  // namespace knotmark::step
