#pragma once
// Marking and reading OCCT shapes: primitives, canonical slot order, exact in-place
// rewrite of B-spline knots and weights (and of every dependent pcurve), checks and extraction.
// The only public header with OCCT types; it needs nothing beyond TopoDS_Shape.

#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include <TopoDS_Shape.hxx>

#include "knotmark/math.h"
#include "knotmark/record.h"
#include "knotmark/result.h"

namespace knotmark {

/// Why a surface direction or an edge curve carries no slot.
enum class SkipReason : std::uint8_t {
  not_bspline,         ///< plane, cylinder, line, circle, ... (nothing to reparameterize)
  periodic,            ///< periodic direction or curve (a map there would not survive a re-read)
  closed,              ///< geometrically closed direction or curve (re-read makes it periodic)
  unclamped,           ///< end multiplicity below degree + 1
  degenerate_edge,     ///< an edge without a 3D curve
  pcurve_not_exact,    ///< a dependent pcurve that has no exact image (conic, offset, ...)
  pcurve_degree_high,  ///< a dependent pcurve of degree q with 2q > 25 (OCCT's maximum degree)
  /// An edge whose pcurve strays from its 3D curve beyond the edge tolerance between the points
  /// that BRepCheck samples: a curve map would move those samples onto the defect.
  edge_not_same_parameter,
  /// The reference knot lies so close to the domain end that the largest offset of the code
  /// would pass it (no increasing map reaches it).
  reference_near_end,
  /// Another primitive has the same control net at the same place (same fingerprint and anchor):
  /// extraction could not tell their slots apart.
  duplicate_net,
  /// The STEP splice cannot rewrite its entity alone (no entity of its own, an entity shared
  /// with another primitive, or users that depend on its parameterization).
  not_spliceable,
  /// An edge whose pcurve crosses its wire (another edge, or itself) away from the vertices: the
  /// face's BRepCheck verdict then depends on where the intersector lands, which a curve map moves.
  crossing_wire,
};
const char* to_string(SkipReason reason) noexcept;

struct SkippedPrimitive {
  std::string what;  ///< e.g. "surface 3 (v)" or "edge 12 (Geom_Line)"
  SkipReason reason;
};

/// A model's slots before embedding: the record, and what was left out and why.
struct Survey {
  CoverRecord record;
  std::vector<SkippedPrimitive> skipped;
  std::size_t surface_slots = 0;
  std::size_t curve_slots = 0;
  std::size_t slots() const noexcept { return record.slots.size(); }
  std::size_t bits(const OffsetCode& code) const noexcept { return slots() * std::size_t(code.bits); }
  std::size_t skipped_for(SkipReason reason) const noexcept;
};

/// Finds the primitives and slots of `shape` (each TShape and each Geom handle once) that can carry
/// a symbol of `code`.  Errors: invalid_argument (null shape), internal (OCCT failure).
Result<Survey> survey(const TopoDS_Shape& shape, const OffsetCode& code = {});
/// survey(shape, code).record.
Result<CoverRecord> make_record(const TopoDS_Shape& shape, const OffsetCode& code = {});

/// What embed did, per slot in record order: the map applied and its offset.
struct EmbedReport {
  std::vector<MobiusMap> maps;
  std::vector<double> offsets_rel;
  std::size_t pcurves_rewritten = 0;
  std::size_t vertices_moved = 0;
};

/// Marks `shape` in place: one symbol per slot of survey(shape, code).record (in its order).
/// All symbols are validated and all new geometry built before the first change, so an error
/// leaves the shape untouched.  Errors: invalid_argument (null shape, wrong count, symbol ≥ 2^L,
/// bad code), no_capacity (no slot), and the math errors for a map that cannot be applied.
Result<EmbedReport> embed(TopoDS_Shape& shape, std::span<const std::uint32_t> symbols, const OffsetCode& code);

/// A deep copy (topology and geometry, sharing kept), e.g. to keep the cover before embed.
Result<TopoDS_Shape> deep_copy(const TopoDS_Shape& shape);

/// Which integrator produced a MarkCheck's area and volume figures.
enum class AreaIntegrator : std::uint8_t {
  /// OCCT's adaptive BRepGProp integrals of cover and stego, each on its own (eps 1e-10, refined
  /// down to 1e-14 where they disagree); its own noise is reported and excused.
  adaptive,
  /// One fixed Gauss–Legendre rule over the cover's parametric domain for each changed face and
  /// its marked copy, the stego integrand taken at the mapped nodes (internal check of a marked
  /// copy only): a faithful mark agrees to rounding, so there is no noise to excuse.
  paired,
};
const char* to_string(AreaIntegrator integrator) noexcept;

/// The exactness figures of a mark. Deviations are relative to the cover's model size.
struct MarkCheck {
  bool valid_before = false, valid_after = false;  ///< BRepCheck_Analyzer
  /// When valid before and not after: the failing sub-shapes and their BRepCheck statuses.
  std::string invalid_after;
  std::size_t faces_before = 0, faces_after = 0, edges_before = 0, edges_after = 0,
              vertices_before = 0, vertices_after = 0;
  double max_tolerance_raise = 0;  ///< max over edges of (after − before), ≤ 0 when none was raised
  double area_before = 0, area_after = 0, area_drift_rel = 0;
  double volume_before = 0, volume_after = 0, volume_drift_rel = 0;
  /// The totals (area_before, volume_before: only the drifts' denominators) are the cover's, over
  /// all its faces: by the paired rule when it measured every changed face and applies to all the
  /// others, else by OCCT's fixed Gauss order (1e-8–1e-5 off on B-spline faces). The changes are integrated face by face on the
  /// faces whose data differ from the cover's (the others are bit-identical and cancel exactly),
  /// by `integrator`: check_mark always uses the adaptive one; the pipeline's check of its marked
  /// copy (check_marked_model) the paired rule on every changed face it applies to
  /// (faces_paired of them; B-spline and elementary surfaces with pcurves) and the adaptive one
  /// on the rest. Adaptive faces: eps 1e-10; where the drift exceeds 1e-10, the faces that carry
  /// it are integrated again on both sides at 1e-12, 1e-13, 1e-14 (finest_eps: the finest used)
  /// and the drifts are those of the finest integrals. The noise: how far those faces' 1e-10
  /// integrals were from the finer ones, the larger of cover and stego, relative to the total
  /// (0 when nothing was refined; paired faces never are: their rule has no noise to excuse).
  double area_noise_rel = 0, volume_noise_rel = 0;
  double finest_eps = 1e-10;
  AreaIntegrator integrator = AreaIntegrator::adaptive;
  std::size_t faces_paired = 0;  ///< changed faces whose change the paired rule measured
  /// Faces whose data differ from the cover's: the ones integrated, checked by BRepCheck and
  /// along their boundaries (all faces when the topologies do not correspond).
  std::size_t faces_compared = 0;
  double max_eval_deviation_rel = 0;        ///< |S(u,v) − S'(g(u),h(v))| over samples
  double max_projection_deviation_rel = 0;  ///< distance of sampled cover points to the stego primitive
  /// Face boundaries: |S(p(t)) − S'(p'(t'))| over every pcurve, t' the stego parameter of the same
  /// edge point; measured when the topologies correspond (a copy), else negative. It shows that a
  /// face is unchanged even where OCCT's adaptive area integrator disagrees with itself.
  double max_boundary_deviation_rel = -1;
  std::size_t primitives_compared = 0, primitives_unmatched = 0;
  /// All figures within their bounds (deviation ≤ 1e-12, drifts ≤ 1e-10, counts equal, ...).
  bool passed() const noexcept;
  /// passed() without the area and volume drifts (for models where the integrator's own noise,
  /// area_noise_rel / volume_noise_rel, exceeds 1e-10; the boundary and deviation figures decide).
  bool geometry_passed() const noexcept;
  std::string summary() const;
};

/// Compares a cover with its marked copy.  Errors: invalid_argument (null shape), internal.
Result<MarkCheck> check_mark(const TopoDS_Shape& cover, const TopoDS_Shape& stego);

/// Why a slot gave no symbol.
enum class Erasure : std::uint8_t {
  none,
  missing,           ///< no primitive of the suspect has this control net
  unmatched,         ///< a matching net with a different knot or weight structure
  unchanged,         ///< the direction reads an offset ≈ 0 (not marked, or the mark was removed)
  offset_out_of_range,
  not_mobius_image,  ///< knots and weights that no rational-linear map explains
};
const char* to_string(Erasure reason) noexcept;

struct SlotReading {
  std::optional<std::uint32_t> symbol;
  Erasure erasure = Erasure::none;
  double offset_rel = 0;
  double residual = 0;
};

/// Reads every slot of `record` from `stego`.  Errors: invalid_argument (null shape), internal.
Result<std::vector<SlotReading>> extract(const CoverRecord& record, const TopoDS_Shape& stego,
                                         const OffsetCode& code);
/// The same, pairing nets under the `choice`-th equally good registration of a moved suspect
/// (0: the preferred one); `choices` receives how many there are (1 when there is no doubt).
Result<std::vector<SlotReading>> extract(const CoverRecord& record, const TopoDS_Shape& stego,
                                         const OffsetCode& code, std::size_t choice, std::size_t& choices);
/// The same, building the record from the cover shape first.
Result<std::vector<SlotReading>> extract(const TopoDS_Shape& cover, const TopoDS_Shape& stego,
                                         const OffsetCode& code);

}  // namespace knotmark
