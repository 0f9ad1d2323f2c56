// Moves of a placement inside its carrier's symmetry and the parameter maps they induce, in
// OCCT's parameterizations (O location, X ref, Y = Z × X, e(u) = cos u·X + sin u·Y):
//   plane     P(u,v) = O + u·X + v·Y
//   cylinder  P(u,v) = O + R·e(u) + v·Z
//   cone      P(u,v) = O + (R + v·sin α)·e(u) + v·cos α·Z
//   sphere    P(u,v) = O + R·cos v·e(u) + R·sin v·Z
//   torus     P(u,v) = O + (R + r·cos v)·e(u) + r·sin v·Z
//   circle    P(t) = O + R·e(t);  line  P(t) = O + t·Z
// Turning X by θ (X' = cos θ·X + sin θ·Y) gives e'(u − θ) = e(u); sliding O along Z by s shifts v
// by s (cone: v by s / cos α, with R' = R + s·tan α keeping R + v·sin α); a plane's slide
// O' = O + a·X + b·Y and turn give (u', v') = rot(−θ)·(u − a, v − b).
#include <cmath>
#include <string>

#include "knotmark/placement.h"
#include "vec.h"

namespace knotmark {

using namespace detail;  // vector arithmetic on Vec3

namespace {

constexpr double half_pi = 1.5707963267948966;
/// Rotation test of Affine2::is_rotation: a few thousand ulps of cos θ and sin θ.
constexpr double rotation_tolerance = 1e-12;

bool is_surface(CarrierKind kind) noexcept {
  return kind != CarrierKind::circle && kind != CarrierKind::line;
}

Result<void> check_move(const Carrier& carrier, const PlacementMove& move) {
  if (!std::isfinite(move.angle) || !std::isfinite(move.along_axis) || !std::isfinite(move.in_plane[0]) ||
      !std::isfinite(move.in_plane[1]))
    return fail(Errc::invalid_argument, "non-finite placement move");
  const CarrierKind kind = carrier.kind;
  const bool slides_axis = kind == CarrierKind::cylinder || kind == CarrierKind::cone || kind == CarrierKind::line;
  if (move.angle != 0.0 && kind == CarrierKind::line)
    return fail(Errc::invalid_argument, "a line has no angle freedom");
  if (move.along_axis != 0.0 && !slides_axis)
    return fail(Errc::invalid_argument, "this carrier cannot slide along its axis");
  if ((move.in_plane[0] != 0.0 || move.in_plane[1] != 0.0) && kind != CarrierKind::plane)
    return fail(Errc::invalid_argument, "only a plane slides inside itself");
  return {};
}

}  // namespace

Result<void> validate(const Carrier& carrier) {
  const Frame& f = carrier.frame;
  const bool with_ref = carrier.kind != CarrierKind::line;
  if (!detail::finite(f.location) || !detail::finite(f.axis) || (with_ref && !detail::finite(f.ref)))
    return fail(Errc::ambiguous_frame, "carrier frame with a non-finite coordinate");
  if (!(std::abs(norm(f.axis) - 1.0) <= frame_unit_tolerance))
    return fail(Errc::ambiguous_frame, "carrier axis is not a unit direction");
  if (with_ref && !(std::abs(norm(f.ref) - 1.0) <= frame_unit_tolerance &&
                    std::abs(dot(f.axis, f.ref)) <= frame_orthogonality_tolerance))
    return fail(Errc::ambiguous_frame, "carrier ref is not a unit direction orthogonal to the axis");
  const auto positive = [](double r) { return std::isfinite(r) && r > 0.0; };
  switch (carrier.kind) {
    case CarrierKind::plane:
    case CarrierKind::line: return {};
    case CarrierKind::cylinder:
    case CarrierKind::sphere:
    case CarrierKind::circle:
      if (!positive(carrier.radius)) return fail(Errc::ambiguous_frame, "radius not positive");
      return {};
    case CarrierKind::torus:
      if (!positive(carrier.radius) || !positive(carrier.minor_radius) || !(carrier.minor_radius < carrier.radius))
        return fail(Errc::ambiguous_frame, "torus radii must satisfy 0 < minor < major");
      return {};
    case CarrierKind::cone:
      if (!(std::isfinite(carrier.radius) && carrier.radius >= 0.0))
        return fail(Errc::ambiguous_frame, "cone radius negative");
      if (!(std::abs(carrier.semi_angle) > 0.0 && std::abs(carrier.semi_angle) < half_pi))
        return fail(Errc::ambiguous_frame, "cone semi-angle outside 0 < |a| < pi/2");
      return {};
  }
  return fail(Errc::invalid_argument, "unknown carrier kind");
}

Result<Carrier> apply(const Carrier& carrier, const PlacementMove& move) {
  if (auto ok = validate(carrier); !ok) return Unexpected(ok.error());
  if (auto ok = check_move(carrier, move); !ok) return Unexpected(ok.error());
  Carrier out = carrier;
  const bool with_ref = carrier.kind != CarrierKind::line;
  const Frame f = detail::orthonormal(carrier.frame, with_ref);
  out.frame = f;
  if (move.angle != 0.0) {
    const double c = std::cos(move.angle), s = std::sin(move.angle);
    out.frame.ref = c * f.ref + s * f.y();
  }
  if (carrier.kind == CarrierKind::plane && (move.in_plane[0] != 0.0 || move.in_plane[1] != 0.0))
    out.frame.location = f.location + (move.in_plane[0] * f.ref + move.in_plane[1] * f.y());
  if (move.along_axis != 0.0) {
    out.frame.location = f.location + move.along_axis * f.axis;
    if (carrier.kind == CarrierKind::cone) {
      out.radius = carrier.radius + move.along_axis * std::tan(carrier.semi_angle);
      if (!(out.radius >= 0.0))
        return fail(Errc::invalid_argument, "slide past the cone's apex (radius " + std::to_string(out.radius) + ")");
    }
  }
  return out;
}

Result<Affine2> surface_parameter_map(const Carrier& surface, const PlacementMove& move) {
  if (!is_surface(surface.kind)) return fail(Errc::invalid_argument, "not a surface carrier");
  if (auto moved = apply(surface, move); !moved) return Unexpected(moved.error());
  Affine2 map;
  switch (surface.kind) {
    case CarrierKind::plane: {
      const double c = move.angle != 0.0 ? std::cos(move.angle) : 1.0;
      const double s = move.angle != 0.0 ? std::sin(move.angle) : 0.0;
      const double a = move.in_plane[0], b = move.in_plane[1];
      map.m = {c, s, -s, c};
      map.t = {-(c * a + s * b), s * a - c * b};
      return map;
    }
    case CarrierKind::cylinder: map.t = {-move.angle, -move.along_axis}; return map;
    case CarrierKind::cone: map.t = {-move.angle, -move.along_axis / std::cos(surface.semi_angle)}; return map;
    default: map.t = {-move.angle, 0.0}; return map;  // sphere, torus
  }
}

Result<double> curve_parameter_shift(const Carrier& curve, const PlacementMove& move) {
  if (is_surface(curve.kind)) return fail(Errc::invalid_argument, "not a curve carrier");
  if (auto moved = apply(curve, move); !moved) return Unexpected(moved.error());
  return curve.kind == CarrierKind::circle ? -move.angle : -move.along_axis;
}

Vec2 Affine2::operator()(const Vec2& p) const noexcept {
  if (is_translation()) return {p[0] + t[0], p[1] + t[1]};
  return {m[0] * p[0] + m[1] * p[1] + t[0], m[2] * p[0] + m[3] * p[1] + t[1]};
}

Vec2 Affine2::linear(const Vec2& d) const noexcept {
  if (is_translation()) return d;
  return {m[0] * d[0] + m[1] * d[1], m[2] * d[0] + m[3] * d[1]};
}

Affine2 Affine2::inverse() const noexcept {
  Affine2 inv;
  if (is_translation()) {
    inv.t = {-t[0], -t[1]};
    return inv;
  }
  const double det = m[0] * m[3] - m[1] * m[2];
  inv.m = {m[3] / det, -m[1] / det, -m[2] / det, m[0] / det};
  inv.t = {-(inv.m[0] * t[0] + inv.m[1] * t[1]), -(inv.m[2] * t[0] + inv.m[3] * t[1])};
  return inv;
}

bool Affine2::is_rotation() const noexcept {
  return std::abs(m[0] - m[3]) <= rotation_tolerance && std::abs(m[1] + m[2]) <= rotation_tolerance &&
         std::abs(m[0] * m[0] + m[1] * m[1] - 1.0) <= rotation_tolerance;
}

PeriodicRange shift_periodic(Interval range, double shift, double period) {
  double total = shift - period * std::floor((range.lo + shift) / period);
  // floor of a rounded quotient can be one period off at the window's ends
  if (range.lo + total >= period) total -= period;
  if (range.lo + total < 0.0) total += period;
  return {{range.lo + total, range.hi + total}, total};
}

}  // namespace knotmark
