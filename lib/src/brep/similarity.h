#pragma once
// Internal: similarity transforms (rotation, uniform scale, translation) between point sets, for
// matching a suspect that was moved and rescaled as a whole (docs/ROBUSTNESS.md).

#include <array>
#include <optional>
#include <span>

namespace knotmark::brep {

using Point3 = std::array<double, 3>;

/// x ↦ scale · R · x + shift, R a proper rotation (det +1: a mirror image is another part, and
/// reflecting a model reverses its faces' orientation, so it is not looked for).
struct Similarity {
  double scale = 1.0;
  std::array<std::array<double, 3>, 3> rotation{{{1, 0, 0}, {0, 1, 0}, {0, 0, 1}}};
  Point3 shift{};

  Point3 apply(const Point3& x) const;
  /// The inverse map (scale > 0 assumed).
  Similarity inverse() const;
};

/// The least-squares similarity taking `from[i]` to `to[i]` (Horn 1987, closed form with unit
/// quaternions, symmetric scale). nullopt when the sets differ in size, have fewer than 3 points,
/// or `from` is degenerate (all points nearly on one line, so the rotation is undetermined).
std::optional<Similarity> fit_similarity(std::span<const Point3> from, std::span<const Point3> to);

/// The largest distance |T(from[i]) − to[i]|.
double max_deviation(const Similarity& t, std::span<const Point3> from, std::span<const Point3> to);

}  // namespace knotmark::brep
