#pragma once
// Small vector arithmetic on std::array for the placement code.

#include <cmath>

#include "knotmark/placement.h"

namespace knotmark::detail {

inline Vec3 operator+(const Vec3& a, const Vec3& b) noexcept { return {a[0] + b[0], a[1] + b[1], a[2] + b[2]}; }
inline Vec3 operator-(const Vec3& a, const Vec3& b) noexcept { return {a[0] - b[0], a[1] - b[1], a[2] - b[2]}; }
inline Vec3 operator*(double s, const Vec3& a) noexcept { return {s * a[0], s * a[1], s * a[2]}; }
inline double dot(const Vec3& a, const Vec3& b) noexcept { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
inline Vec3 cross(const Vec3& a, const Vec3& b) noexcept {
  return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}
inline double norm(const Vec3& a) noexcept { return std::hypot(a[0], a[1], a[2]); }
inline bool finite(const Vec3& a) noexcept {
  return std::isfinite(a[0]) && std::isfinite(a[1]) && std::isfinite(a[2]);
}

/// The frame made as orthonormal as rounding allows: Z normalised, X projected normal to Z and
/// normalised (as a reader does). Moves and readings start from it.  \pre non-zero axis and ref.
inline Frame orthonormal(const Frame& frame, bool with_ref) {
  Frame out = frame;
  out.axis = (1.0 / norm(frame.axis)) * frame.axis;
  if (with_ref) {
    const Vec3 projected = frame.ref - dot(out.axis, frame.ref) * out.axis;
    out.ref = (1.0 / norm(projected)) * projected;
  }
  return out;
}

}  // namespace knotmark::detail
