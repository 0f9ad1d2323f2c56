#pragma once
// Test helpers for analytic carriers: OCCT's point formulas written out independently of the
// library, seeded random carriers, and rounding of reals to n significant digits.

#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "knotmark/placement.h"
#include "random_nurbs.h"

namespace knotmark::testing {

inline Vec3 add(const Vec3& a, const Vec3& b) { return {a[0] + b[0], a[1] + b[1], a[2] + b[2]}; }
inline Vec3 scale(double s, const Vec3& a) { return {s * a[0], s * a[1], s * a[2]}; }
inline double dot3(const Vec3& a, const Vec3& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
inline Vec3 cross3(const Vec3& a, const Vec3& b) {
  return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}
inline double distance(const Vec3& a, const Vec3& b) { return std::hypot(a[0] - b[0], a[1] - b[1], a[2] - b[2]); }

/// P(u, v) (curves: P(u)) as OCCT's Geom classes define it (Geom_Plane, Geom_CylindricalSurface,
/// Geom_ConicalSurface, Geom_SphericalSurface, Geom_ToroidalSurface, Geom_Circle, Geom_Line).
inline Vec3 point_at(const Carrier& c, double u, double v = 0.0) {
  const Frame& f = c.frame;
  const Vec3 x = f.ref, y = cross3(f.axis, f.ref), z = f.axis;
  const Vec3 e = add(scale(std::cos(u), x), scale(std::sin(u), y));
  switch (c.kind) {
    case CarrierKind::plane: return add(f.location, add(scale(u, x), scale(v, y)));
    case CarrierKind::cylinder: return add(f.location, add(scale(c.radius, e), scale(v, z)));
    case CarrierKind::cone:
      return add(f.location, add(scale(c.radius + v * std::sin(c.semi_angle), e), scale(v * std::cos(c.semi_angle), z)));
    case CarrierKind::sphere:
      return add(f.location, add(scale(c.radius * std::cos(v), e), scale(c.radius * std::sin(v), z)));
    case CarrierKind::torus:
      return add(f.location, add(scale(c.radius + c.minor_radius * std::cos(v), e), scale(c.minor_radius * std::sin(v), z)));
    case CarrierKind::circle: return add(f.location, scale(c.radius, e));
    case CarrierKind::line: return add(f.location, scale(u, z));
  }
  return {};
}

inline Vec3 random_unit(Rng& rng) {
  for (;;) {
    const Vec3 d{uniform(rng, -1, 1), uniform(rng, -1, 1), uniform(rng, -1, 1)};
    const double n = std::hypot(d[0], d[1], d[2]);
    if (n > 0.1 && n <= 1.0) return scale(1.0 / n, d);
  }
}

/// A random orthonormal frame whose location lies in [−size, size]³.
inline Frame random_frame(Rng& rng, double size) {
  Frame f;
  f.location = {uniform(rng, -size, size), uniform(rng, -size, size), uniform(rng, -size, size)};
  f.axis = random_unit(rng);
  const Vec3 other = random_unit(rng);
  const Vec3 x = cross3(f.axis, other);
  f.ref = scale(1.0 / std::hypot(x[0], x[1], x[2]), x);
  return f;
}

inline constexpr CarrierKind all_kinds[] = {CarrierKind::plane,  CarrierKind::cylinder, CarrierKind::cone,
                                            CarrierKind::sphere, CarrierKind::torus,    CarrierKind::circle,
                                            CarrierKind::line};

/// A random carrier of `kind` in a model of `size`: radii 0.001..0.5 of the size, cone angles
/// 5°..80° of either sign.
inline Carrier random_carrier(Rng& rng, CarrierKind kind, double size) {
  Carrier c;
  c.kind = kind;
  c.frame = random_frame(rng, size);
  c.radius = size * std::exp(uniform(rng, std::log(1e-3), std::log(0.5)));
  c.minor_radius = c.radius * uniform(rng, 0.05, 0.9);
  const double degree = 0.017453292519943295;
  c.semi_angle = uniform(rng, 5.0, 80.0) * degree * (uniform(rng, 0, 1) < 0.5 ? -1.0 : 1.0);
  return c;
}

/// x rounded to `digits` significant decimal digits, as a writer printing %.{digits-1}E would.
inline double round_digits(double x, int digits) {
  char text[64];
  std::snprintf(text, sizeof text, "%.*E", digits - 1, x);
  return std::strtod(text, nullptr);
}
inline Vec3 round_digits(const Vec3& v, int digits) {
  return {round_digits(v[0], digits), round_digits(v[1], digits), round_digits(v[2], digits)};
}

/// The carrier with every real of its placement and shape rounded (the suspect of a 6-digit re-export).
inline Carrier rounded(const Carrier& c, int digits) {
  Carrier out = c;
  out.frame.location = round_digits(c.frame.location, digits);
  out.frame.axis = round_digits(c.frame.axis, digits);
  out.frame.ref = round_digits(c.frame.ref, digits);
  out.radius = round_digits(c.radius, digits);
  out.minor_radius = round_digits(c.minor_radius, digits);
  out.semi_angle = round_digits(c.semi_angle, digits);
  return out;
}

}  // namespace knotmark::testing
