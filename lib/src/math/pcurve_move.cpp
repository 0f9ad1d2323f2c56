// What a placement move does to the pcurves written on the old parameters. A rational B-spline is
// affinely invariant (A·Σ Nᵢwᵢpᵢ/Σ Nᵢwᵢ + b = Σ Nᵢwᵢ(A·pᵢ + b)/Σ Nᵢwᵢ), so a parameter map of
// its surface maps the poles and keeps weights and knots; a shift of its edge's parameter shifts
// the knots and keeps poles and weights. Lines and circles map their point, centre and axes.
#include <cmath>
#include <string>

#include "bspline.h"
#include "knotmark/placement.h"

namespace knotmark {

Result<Nurbs> transform(const Nurbs& pcurve, const Affine2& map) {
  if (pcurve.dim != 2) return fail(Errc::invalid_argument, "a pcurve has dimension 2");
  if (auto ok = detail::check_curve(pcurve); !ok) return Unexpected(ok.error());
  Nurbs out = pcurve;
  for (std::size_t i = 0; i + 1 < out.poles.size(); i += 2) {
    const Vec2 p = map({pcurve.poles[i], pcurve.poles[i + 1]});
    out.poles[i] = p[0];
    out.poles[i + 1] = p[1];
  }
  return out;
}

Result<Line2> transform(const Line2& line, const Affine2& map) {
  if (!map.is_rotation()) return fail(Errc::invalid_argument, "a line pcurve keeps its parameter only under a rigid map");
  return Line2{map(line.point), map.linear(line.direction)};
}

Result<Conic2> transform(const Conic2& conic, const Affine2& map) {
  if (!map.is_rotation()) return fail(Errc::invalid_argument, "a conic pcurve keeps its radii only under a rigid map");
  Conic2 out = conic;
  out.centre = map(conic.centre);
  out.x_dir = map.linear(conic.x_dir);
  out.y_dir = map.linear(conic.y_dir);
  return out;
}

Result<Nurbs> shift_parameter(const Nurbs& pcurve, double shift) {
  if (!std::isfinite(shift)) return fail(Errc::invalid_argument, "non-finite parameter shift");
  if (auto ok = detail::check_curve(pcurve); !ok) return Unexpected(ok.error());
  Nurbs out = pcurve;
  for (double& k : out.knots.knots) k += shift;
  for (std::size_t i = 1; i < out.knots.knots.size(); ++i)
    if (!(out.knots.knots[i - 1] < out.knots.knots[i]))
      return fail(Errc::invalid_argument, "knots collapse when shifted by " + std::to_string(shift));
  return out;
}

Line2 shift_parameter(const Line2& line, double shift) {
  return {{line.point[0] - shift * line.direction[0], line.point[1] - shift * line.direction[1]}, line.direction};
}

Result<Conic2> shift_parameter(const Conic2& conic, double shift) {
  if (conic.major != conic.minor)
    return fail(Errc::invalid_argument, "an ellipse pcurve has no exact image under a parameter shift");
  if (shift == 0.0) return conic;
  // c(t + θ) with θ = −shift: x' = cos θ·x + sin θ·y, y' = −sin θ·x + cos θ·y, in the conic's own sense.
  const double c = std::cos(shift), s = -std::sin(shift);
  Conic2 out = conic;
  out.x_dir = {c * conic.x_dir[0] + s * conic.y_dir[0], c * conic.x_dir[1] + s * conic.y_dir[1]};
  out.y_dir = {c * conic.y_dir[0] - s * conic.x_dir[0], c * conic.y_dir[1] - s * conic.x_dir[1]};
  return out;
}

}  // namespace knotmark
