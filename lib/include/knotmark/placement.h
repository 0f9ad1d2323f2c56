#pragma once
// Analytic carriers: the placement (location, axis, ref direction) of an elementary surface or
// edge curve, its moves inside the geometry's own symmetry, the exact maps they induce on
// parameters and pcurves, and their offset coding. Pure C++, no OCCT. Formulas: docs/math.md.

#include <array>
#include <cstdint>
#include <span>
#include <vector>

#include "knotmark/math.h"
#include "knotmark/result.h"

namespace knotmark {

using Vec2 = std::array<double, 2>;
using Vec3 = std::array<double, 3>;

/// A right-handed orthonormal frame: location O, axis Z, ref X, and Y = Z × X (never stored, so
/// never left-handed).
struct Frame {
  Vec3 location{0.0, 0.0, 0.0};
  Vec3 axis{0.0, 0.0, 1.0};
  Vec3 ref{1.0, 0.0, 0.0};
  Vec3 y() const noexcept;
};

/// Largest | |d| − 1 | of a placement direction, and largest |Z·X| after normalising, accepted as a
/// frame: directions written with 5 or more significant digits pass (their error is ≤ 1e-5); a
/// larger misfit is not a unit orthogonal pair, and a reader would rewrite it.
inline constexpr double frame_unit_tolerance = 1e-4;
inline constexpr double frame_orthogonality_tolerance = 1e-4;

/// The frame a reader builds from a placement: axis normalised, ref projected normal to the axis
/// and normalised. Errors: invalid_argument (a non-finite coordinate), ambiguous_frame (a zero,
/// non-unit or non-orthogonal direction beyond the tolerances, which includes a ref parallel to
/// the axis).
Result<Frame> make_frame(const Vec3& location, const Vec3& axis, const Vec3& ref_direction);

/// The carriers with a continuous placement freedom. An ellipse has none (only the half turn).
enum class CarrierKind { plane, cylinder, cone, sphere, torus, circle, line };

/// An elementary surface or edge curve in OCCT's parameterization (docs/math.md). A line keeps its
/// point in frame.location and its direction in frame.axis; its ref is ignored.
struct Carrier {
  CarrierKind kind = CarrierKind::plane;
  Frame frame;
  double radius = 0.0;        ///< cylinder, sphere, circle; cone at v = 0; torus major
  double minor_radius = 0.0;  ///< torus
  double semi_angle = 0.0;    ///< cone, radians, 0 < |α| < π/2
};

/// Errors: ambiguous_frame (frame not orthonormal within the tolerances, a radius ≤ 0 or
/// non-finite, a torus with minor ≥ major radius, a cone angle outside 0 < |α| < π/2; a cone
/// may have radius 0 at its location).
Result<void> validate(const Carrier& carrier);

/// A move of a placement inside its carrier's symmetry: ref turned by `angle` about the axis, and
/// the location slid along the axis (cylinder, cone, line) or inside the plane (plane: by
/// in_plane[0]·X + in_plane[1]·Y in the old frame). A cone's radius follows: R' = R + s·tan α.
struct PlacementMove {
  double angle = 0.0;
  double along_axis = 0.0;
  Vec2 in_plane{0.0, 0.0};
};

/// The same point set in the moved placement. Errors: ambiguous_frame (invalid carrier),
/// invalid_argument (non-finite move, a freedom the kind does not have, a cone radius that
/// would become negative).
Result<Carrier> apply(const Carrier& carrier, const PlacementMove& move);

/// p' = m·p + t on 2-D points, m row-major.
struct Affine2 {
  std::array<double, 4> m{1.0, 0.0, 0.0, 1.0};
  Vec2 t{0.0, 0.0};

  Vec2 operator()(const Vec2& p) const noexcept;
  Vec2 linear(const Vec2& d) const noexcept;  ///< m·d, for directions
  Affine2 inverse() const noexcept;           ///< \pre det m ≠ 0
  bool is_translation() const noexcept { return m == std::array<double, 4>{1.0, 0.0, 0.0, 1.0}; }
  /// m orthogonal with det +1 within 1e-12 (a rotation: keeps lengths, angles and handedness).
  bool is_rotation() const noexcept;
};

/// A surface's old (u, v) → new (u', v') under `move`: a rotation and translation on a plane,
/// a translation on the others. Errors: as apply; invalid_argument for a curve kind.
Result<Affine2> surface_parameter_map(const Carrier& surface, const PlacementMove& move);

/// An edge curve's t' = t + shift under `move` (circle: −θ, line: −s). Errors: as apply;
/// invalid_argument for a surface kind.
Result<double> curve_parameter_shift(const Carrier& curve, const PlacementMove& move);

inline constexpr double two_pi = 6.283185307179586;

/// A range [lo, hi] in a periodic direction after t' = t + shift, with a whole number of periods
/// added so that lo' lies in [0, period) (lo' = period only when lo + shift lies within rounding
/// below a multiple of the period). `shift` is the total shift used (the caller's plus periods).
struct PeriodicRange {
  Interval range;
  double shift = 0.0;
};
/// \pre period > 0, finite input.
PeriodicRange shift_periodic(Interval range, double shift, double period);

/// 2-D pcurve geometry besides B-splines: a line p + t·d and a circle or ellipse
/// c + a·cos t·x + b·sin t·y (x, y unit and orthogonal, either handedness).
struct Line2 {
  Vec2 point{0.0, 0.0};
  Vec2 direction{1.0, 0.0};
};
struct Conic2 {
  Vec2 centre{0.0, 0.0};
  Vec2 x_dir{1.0, 0.0};
  Vec2 y_dir{0.0, 1.0};
  double major = 1.0;  ///< a, along x_dir
  double minor = 1.0;  ///< b, along y_dir; a circle has a = b
};

/// The image of a pcurve under a parameter map on its surface, on the same parameter t: poles
/// mapped, weights and knots unchanged. Errors: invalid_argument (dim ≠ 2, invalid curve).
Result<Nurbs> transform(const Nurbs& pcurve, const Affine2& map);
/// Lines and conics: errors invalid_argument unless map.is_rotation() (a line's parameter is arc
/// length and a conic's radii are kept only under a rigid map; every move's map is rigid).
Result<Line2> transform(const Line2& line, const Affine2& map);
Result<Conic2> transform(const Conic2& conic, const Affine2& map);

/// The pcurve on its edge's new parameter t' = t + shift: c'(t') = c(t' − shift).
/// B-spline: knots + shift. Errors: invalid_argument (invalid curve, knots that collapse in rounding).
Result<Nurbs> shift_parameter(const Nurbs& pcurve, double shift);
/// Line: the point moves by −shift·d.
Line2 shift_parameter(const Line2& line, double shift);
/// Circle: x and y turn by −shift in the conic's own sense. Errors: invalid_argument for an ellipse
/// (a ≠ b: a shifted ellipse is not an ellipse with the same axes).
Result<Conic2> shift_parameter(const Conic2& conic, double shift);

/// One slot per freedom, in this order for each kind: plane {angle, in_plane_x, in_plane_y};
/// cylinder, cone {angle, along_axis}; sphere, torus, circle {angle}; line {along_axis}.
enum class Freedom { angle, along_axis, in_plane_x, in_plane_y };
std::vector<Freedom> freedoms(CarrierKind kind);

/// Angles in turns of the full circle, on [1/32, 31/32]: a read within 1/32 turn of the cover's
/// own frame (less half a bin) is an erasure, never a symbol.
OffsetCode angle_code(int bits);
/// Slides relative to the model size, on [1/32, 1/2]; positive (a cone slides where it widens).
OffsetCode slide_code(int bits);

/// Largest L at which a slide symbol survives rounding of every real to 6 significant digits
/// (measured margin 8 at L = 12, 2 at 14, 0.5 at 16). Angles survive at every L ≤ 16 (margin ≥ 50).
inline constexpr int max_six_digit_slide_bits = 12;

/// The move that carries `symbols` (one per freedom, in freedoms() order) with L = bits.
/// `size` is the model size: the largest absolute coordinate of the cover model's bounding box.
/// Errors: invalid_argument (symbol count, symbol ≥ 2^L, bits outside 1..16, size ≤ 0 or
/// non-finite), and apply's errors.
Result<PlacementMove> placement_move(const Carrier& cover, std::span<const std::uint32_t> symbols, int bits,
                                     double size);

/// A residual above this reads every slot of the carrier as an erasure: far above the misfit of a
/// suspect whose reals were rounded to 6 significant digits (measured ≤ 7e-6), far below a re-framing (a
/// reversed axis is 2, a tilted one its angle, a location off the axis its distance).
inline constexpr double placement_fit_tolerance = 1e-3;

/// The move from `cover` to `suspect` (both in the cover's coordinates), and the residual: the
/// largest misfit of the suspect against a pure move (axis chord, off-axis or off-plane distance
/// and radius misfits over `size`, a cone's normal to its surface, cone angle in radians); 0 for
/// an exact move.
struct MoveFit {
  PlacementMove move;
  double residual = 0.0;
};
/// Errors: invalid_argument (different kinds, size ≤ 0 or non-finite), ambiguous_frame (either
/// carrier invalid).
Result<MoveFit> fit_move(const Carrier& cover, const Carrier& suspect, double size);

/// One reading per freedom (freedoms() order): the symbol, or offset_out_of_range (outside the
/// code, e.g. the cover's own frame) or not_placement_move (residual above the tolerance).
/// Errors of fit_move are returned for every freedom.
std::vector<Result<std::uint32_t>> read_symbols(const Carrier& cover, const Carrier& suspect, int bits, double size);

}  // namespace knotmark
