#pragma once
// The cover record: what extraction needs of the original model, as plain C++ values (no OCCT).
// A registry stores it; extraction works from it without the original shape.

#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <vector>

#include "knotmark/math.h"
#include "knotmark/settings.h"

namespace knotmark {

/// 32 bytes of BLAKE2b over a primitive's quantized, canonically oriented control net.
using Fingerprint = std::array<std::uint8_t, 32>;

enum class PrimitiveKind : std::uint8_t { surface, curve };

/// One B-spline surface or edge curve of the cover, as it was before the mark.
struct PrimitiveRecord {
  Fingerprint fingerprint{};
  PrimitiveKind kind = PrimitiveKind::surface;
  /// Which of the pole-grid symmetries (bit 0: swap u/v, bit 1: reverse u, bit 2: reverse v, applied
  /// in that order; a curve uses bit 1 only) maps this net to its canonical form.
  std::uint8_t orientation = 0;
  KnotVector u;               ///< the only direction of a curve
  KnotVector v;               ///< surfaces only
  WeightGrid weights;         ///< rows = poles along u, cols = poles along v (1 for a curve); all 1 if non-rational
  /// A closed, non-periodic direction whose last pole row repeats the first: left out of the
  /// fingerprint and of weight comparisons (the STEP reader drops it when it makes the direction periodic).
  bool repeated_u = false, repeated_v = false;
  /// Up to 8 poles of the canonical net (corners and mid-edges), for tolerant matching when a
  /// quantized coordinate fell on the other side of a rounding boundary.
  std::vector<std::array<double, 3>> sample_poles;
  /// The mean of the vertex points of the faces or edges on this primitive (in the part's frame):
  /// tells apart primitives whose nets are identical (e.g. the iso curves of two faces on one surface).
  std::array<double, 3> anchor{};
  /// Where the primitive's occurrences sit in the model, for an assembly (the model places its
  /// faces or edges with at least two different locations): one row-major 3×4 affine map
  /// (linear part | translation) per distinct location, from the part's frame (that of
  /// sample_poles and anchor) to the model's. Empty for a single part, and in records written
  /// before it existed; then matching works in the part's frame only.
  std::vector<std::array<double, 12>> instances;
};

enum class SlotKind : std::uint8_t { surface_u, surface_v, curve };

/// One slot: a direction of a primitive. Its knots and weights are the primitive's.
struct SlotRecord {
  SlotKind kind = SlotKind::surface_u;
  std::size_t primitive = 0;  ///< index into CoverRecord::primitives
};

/// What kind of surface a face lies on (OCCT's GeomAbs_SurfaceType, after unwrapping trims).
enum class SurfaceKind : std::uint8_t {
  plane, cylinder, cone, sphere, torus, bspline, bezier, revolution, extrusion, offset, other
};
const char* to_string(SurfaceKind kind) noexcept;  ///< "plane", "cylinder", ..., "bspline", "other"

/// A face of the cover, described independently of its parameterization and of entity order
/// (exact rule: docs/brep.md, "Face prints"). Lengths are in quanta of 1e-9 of the model size,
/// directions and angles in quanta of 1e-9.
struct FacePrint {
  SurfaceKind kind = SurfaceKind::other;
  /// The surface as a point set, canonical: plane (normal, offset), cylinder (axis, foot, radius),
  /// cone (apex, opening axis, half-angle), sphere (centre, radius), torus (centre, axis, radii);
  /// B-spline and Bezier (degrees, pole counts, pole centroid, pole spread); others sample points.
  std::vector<std::int64_t> surface;
  Fingerprint net{};  ///< B-spline surfaces: the control-net fingerprint (else zero)
  /// 64 bits of BLAKE2b over the data that fixes the parameterization as well (analytic: the whole
  /// placement; B-spline: normalised knots and weights): equal prints with other parameters are a
  /// reparameterization.
  std::uint64_t parameters = 0;
  /// B-spline and Bezier surfaces without slots (record format 3; empty before): the data hashed
  /// into `parameters` (normalised knots with multiplicities, weights relative to the largest, in
  /// quanta of 1e-9), so that a rounded re-export compares within a tolerance instead of exactly.
  std::vector<std::int64_t> parameter_values;
  /// The boundary: non-degenerate edges, vertices, then the quantized centroid (x, y, z) and RMS
  /// spread of the vertex points (mark, re-read and re-order leave vertices where they are).
  std::uint32_t edges = 0, vertices = 0;
  std::array<std::int64_t, 4> vertex_moments{};
  /// Assembly instances of this face (its located occurrences in the model); the print itself is
  /// taken once, in the part's frame.
  std::uint32_t instances = 1;
  std::uint64_t entity = 0;  ///< STEP #id of the face's surface in the cover file (0: unknown)
  /// Index into CoverRecord::primitives when the face's surface carries slots.
  std::optional<std::uint32_t> primitive;
};

/// A B-spline net of the cover that carries no slot. Record formats 1 and 2 kept only its
/// fingerprint; format 3 adds what the tolerant and registered matching of nets needs (as in
/// PrimitiveRecord), so that a rounded or moved suspect still finds it.
struct NetRecord {
  Fingerprint fingerprint{};
  PrimitiveKind kind = PrimitiveKind::surface;
  /// Degree and pole count along u, then v (a curve: v = 0, 0); repeated rows left out.
  std::array<std::uint32_t, 4> structure{};
  std::vector<std::array<double, 3>> sample_poles;  ///< empty: a record from before format 3
  std::array<double, 3> anchor{};
};

struct CoverRecord {
  std::vector<PrimitiveRecord> primitives;  ///< the markable primitives, in slot order of first use
  std::vector<SlotRecord> slots;            ///< in embedding order (docs/brep.md)
  double model_size = 0;                    ///< bounding-box diagonal; sets the fingerprint quantum
  /// Fingerprints of the cover's other B-spline nets (no slot), so that a verifier can tell a
  /// missing or added primitive among them too.
  std::vector<NetRecord> unmarked_nets;
  /// One print per face TShape, in exploration order; empty optional for records written before
  /// face prints existed (record format 1): then verify gives no per-face verdicts.
  std::optional<std::vector<FacePrint>> faces;
  /// The settings the cover was read and marked with; extraction reads its slots with them.
  /// Records written before they were stored (formats 1 to 3) were all made with the defaults.
  MarkSettings settings;
};

/// The direction of `slot` and its weight grid direction.
inline const KnotVector& slot_knots(const CoverRecord& record, const SlotRecord& slot) {
  const PrimitiveRecord& p = record.primitives[slot.primitive];
  return slot.kind == SlotKind::surface_v ? p.v : p.u;
}
inline Direction slot_direction(const SlotRecord& slot) {
  return slot.kind == SlotKind::surface_v ? Direction::v : Direction::u;
}

}  // namespace knotmark
