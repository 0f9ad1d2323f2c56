#pragma once
// The mathematical heart of knotmark (Ohbuchi, Masuda & Aono): rational-linear (Möbius)
// reparameterization of NURBS directions, offset coding, reading a map back, and exact pcurve
// images. Pure C++, no OCCT. All knot vectors are given as distinct values with multiplicities.

#include <array>
#include <cstdint>
#include <span>
#include <vector>

#include "knotmark/result.h"

namespace knotmark {

/// Highest B-spline degree the OCCT layers can hold (Geom_BSplineCurve::MaxDegree() in 7.6).
/// map_pcurve refuses pcurves whose image would exceed it (degree 2q > 25, i.e. q > 12).
inline constexpr int max_bspline_degree = 25;

struct Interval {
  double lo = 0.0;
  double hi = 1.0;
  double length() const noexcept { return hi - lo; }
};

/// s = g(u) = (a·u + b) / (c·u + d). The identity is (1, 0, 0, 1).
///
/// Stored in a centred form, s = s0 + slope·x / (1 + kappa·x) with x = u − u0, which is the same
/// map written around a point u0 of the domain: evaluating it there is accurate to the rounding of
/// s even for knot ranges far from 0 such as [131, 135], where (a·u + b)/(c·u + d) cancels digits.
/// a(), b(), c(), d() give the equivalent global coefficients (normalised so that c·u0 + d = 1).
class MobiusMap {
 public:
  MobiusMap() = default;  ///< the identity
  /// \pre (a, b, c, d) finite with a·d − b·c ≠ 0 (otherwise the map is degenerate: never increasing).
  MobiusMap(double a, double b, double c, double d);

  /// s = s0 + slope·(u − u0) / (1 + kappa·(u − u0)): g(u0) = s0, g'(u0) = slope, pole u0 − 1/kappa.
  static MobiusMap centred(double u0, double s0, double slope, double kappa) noexcept;

  /// The map through three point pairs {u, s} (paper eq. 10-11), in any order; collinear points
  /// give the affine map through them.
  /// Errors: invalid_argument (non-finite or coincident u or s), map_not_increasing.
  static Result<MobiusMap> through(const std::array<std::array<double, 2>, 3>& points);

  /// The map on `domain` with both ends fixed and g(u_ref) = u_ref + offset_rel·domain.length();
  /// offset 0 gives exactly the identity. Its pole always lies outside the domain.
  /// \pre domain.lo < u_ref < domain.hi.  Errors: invalid_argument (also for non-finite input),
  /// map_not_increasing (u_ref + offset outside the open domain: no increasing map reaches it).
  static Result<MobiusMap> with_offset(Interval domain, double u_ref, double offset_rel);

  double operator()(double u) const noexcept;
  double derivative(double u) const noexcept;  ///< g'(u) = slope / (1 + kappa·x)²
  MobiusMap inverse() const noexcept;
  /// The same map in centred form around u0 (for accurate evaluation near u0). \pre u0 ≠ pole().
  MobiusMap centred_at(double u0) const noexcept;
  /// The pole −d/c; ±infinity for an affine map.
  double pole() const noexcept;
  /// g'(u) > 0 on the whole closed domain, the pole outside it (paper eq. 7).
  bool is_increasing_on(Interval domain) const noexcept;
  bool pole_outside(Interval domain) const noexcept;
  bool is_identity() const noexcept { return kappa_ == 0.0 && slope_ == 1.0 && s0_ == u0_; }
  bool is_affine() const noexcept { return kappa_ == 0.0; }

  double a() const noexcept { return s0_ * kappa_ + slope_; }
  double b() const noexcept { return s0_ - a() * u0_; }
  double c() const noexcept { return kappa_; }
  double d() const noexcept { return 1.0 - kappa_ * u0_; }

  double centre() const noexcept { return u0_; }
  double centre_image() const noexcept { return s0_; }
  double slope() const noexcept { return slope_; }
  double kappa() const noexcept { return kappa_; }

 private:
  double u0_ = 0.0, s0_ = 0.0, slope_ = 1.0, kappa_ = 0.0;
};

/// L-bit symbols <-> relative offsets in [min_rel, max_rel] (paper eq. 12), decided with a margin
/// of half a bin beyond either end.
struct OffsetCode {
  int bits = 8;            ///< L, 1..16
  double min_rel = 0.001;  ///< Dmin, relative to the domain length (the paper's value)
  double max_rel = 0.01;   ///< Dmax

  /// Errors: invalid_argument (bad configuration or symbol ≥ 2^L).
  Result<double> offset(std::uint32_t symbol) const;
  /// Errors: offset_out_of_range beyond half a bin outside [Dmin, Dmax].
  Result<std::uint32_t> symbol(double offset_rel) const;
  double bin_width() const noexcept { return (max_rel - min_rel) / double(1u << bits); }
};

/// One parameter direction of a B-spline: degree and distinct knots with multiplicities.
/// Valid when degree ≥ 1, knots finite and strictly increasing, 1 ≤ mults ≤ degree + 1, and
/// Σ mults ≥ 2·(degree + 1). Clamped (end mults degree + 1) or not: the flat knots outside the
/// domain then count as knots like any other.
struct KnotVector {
  int degree = 0;
  std::vector<double> knots;
  std::vector<int> mults;

  std::size_t pole_count() const noexcept;  ///< Σ mults − degree − 1 (0 if that is negative)
  Interval domain() const noexcept;         ///< [flat[p], flat[n]] of the flat knots ({0, 0} if invalid)
  std::vector<double> flat() const;
};

/// Errors: degree_zero, too_few_knots (also for non-increasing knots and impossible multiplicities).
Result<void> validate(const KnotVector& direction);

/// Where the offset is read: the middle interior knot (paper: i = ⌊m/2⌋ of the flat knots, which
/// for clamped vectors is flat interior knot ⌊(k−1)/2⌋ of k) if any, else the domain midpoint.
/// \pre validate(direction).
double reference_parameter(const KnotVector& direction);

/// A direction after a map: new knots (end knots bit-exact), and one weight factor per pole along
/// the direction (paper eq. 9 times a common factor that keeps them near 1).
struct Reparameterization {
  KnotVector knots;
  std::vector<double> weight_factors;
};

/// \pre the direction is open: the caller (who knows about periodicity) must never pass a closed or
/// periodic direction with a non-affine map (the STEP reader would drop the last pole row, whose
/// weights the map changed); this function cannot tell.
/// The map must be increasing, with its pole outside, on the whole flat knot range (the domain for
/// clamped vectors; for unclamped ones the external knots are mapped and enter eq. 9 too). Domain
/// end knots that the map fixes up to rounding are copied bit-exactly.
/// Errors: degree_zero, too_few_knots, map_not_increasing (also when distinct knots would
/// collapse in rounding), pole_in_domain.
Result<Reparameterization> reparameterize(const KnotVector& direction, const MobiusMap& map);

/// A rational curve (any dimension ≥ 1): poles stored as dim consecutive doubles each.
struct Nurbs {
  KnotVector knots;
  int dim = 3;
  std::vector<double> poles;    ///< pole_count() · dim
  std::vector<double> weights;  ///< pole_count(); all 1 for a non-rational curve
};

/// The same curve traced by s = map(u): same poles, degree and counts.
/// Errors: as reparameterize, and invalid_argument (dim < 1, pole or weight count, weight ≤ 0).
Result<Nurbs> reparameterize(const Nurbs& curve, const MobiusMap& map);

/// A surface's weights, `rows` = poles along u, `cols` = poles along v, row-major (w[i·cols + j]).
struct WeightGrid {
  std::size_t rows = 0, cols = 0;
  std::vector<double> w;
};
enum class Direction { u, v };

/// Multiplies row i (Direction::u) or column j (Direction::v) by factors[i or j].
/// Errors: invalid_argument for a size mismatch.
Result<WeightGrid> apply_factors(const WeightGrid& grid, Direction dir, std::span<const double> factors);

/// Per-pole ratios along `dir` of stego/cover weights, each up to one common factor.
/// Errors: invalid_argument (shape mismatch, non-positive weights).
Result<std::vector<double>> direction_ratios(const WeightGrid& cover, const WeightGrid& stego, Direction dir);

/// fit_map's residual tolerance for exact data: above the ~1e-12 noise of a 12-digit re-export.
inline constexpr double default_fit_tolerance = 1e-9;

/// The map fitted from cover and stego knots and weight ratios of one direction.
struct MapFit {
  MobiusMap map;         ///< in the cover's parameter; the stego's knot range is renormalised to it
  double offset_rel = 0; ///< (g(u_ref) − u_ref) / domain length
  double residual = 0;   ///< RMS misfit of knots and weight ratios, relative to the domain length
};

/// Least squares over all knots and weight ratios (one per pole of the direction, stego/cover);
/// insensitive to a common weight factor and to an affine renormalisation of the stego knot range.
/// A direction without interior knots is read from its weight ratios alone (the map shows there).
/// An unchanged direction reads offset 0.
/// Errors: degree_zero / too_few_knots for an invalid direction, invalid_argument for mismatched
/// structure (degree, knot count, mults, ratio count, ratio ≤ 0), not_mobius_image when the
/// residual exceeds `tolerance` or no increasing map fits.
Result<MapFit> fit_map(const KnotVector& cover, const KnotVector& stego,
                       std::span<const double> weight_ratios, double tolerance = default_fit_tolerance);

/// The significant decimal digits a set of values carries: the most that any of them needs to
/// round-trip (shortest decimal form), 1..17. A file written with 8 digits gives 8, one written
/// by OCCT with its defaults 12–17.
int carried_digits(std::span<const double> values);

/// fit_map's tolerance for a stego direction whose knots and weights carry `digits` significant
/// digits: twice the largest rounding error those digits allow on the normalised knots
/// (half a unit in the last digit, over the stego domain length) and on the log weights, never
/// below default_fit_tolerance. The symbol is still decided by its bin, so the bound is only
/// useful while it stays well inside a bin (callers cap it; see read_direction).
double fit_tolerance(const KnotVector& stego, std::span<const double> stego_weights, int digits);

/// The exact image of a 2-D rational pcurve c(t) under (u, v) → (gu(u), gv(v)) on the same
/// parameter t: degree q when both maps are affine (poles mapped), else degree 2q, clamped on the
/// curve's domain, interior multiplicity q + m for an original multiplicity m (all 2q instead if
/// that reduced form would have a non-positive weight).
/// Errors: invalid_argument (dim ≠ 2, invalid curve, interior multiplicity > q, 2q >
/// max_bspline_degree), pole_in_domain (a map's pole may be met by the curve: the test is on the
/// Bézier control polygons, so it is conservative).
Result<Nurbs> map_pcurve(const Nurbs& curve, const MobiusMap& gu, const MobiusMap& gv);

/// Evaluates a Nurbs at u (de Boor on the homogeneous poles); used by tests and checks. Outside the
/// domain it extends the end pieces. Returns an empty vector for an invalid curve.
std::vector<double> evaluate(const Nurbs& curve, double u);

}  // namespace knotmark
