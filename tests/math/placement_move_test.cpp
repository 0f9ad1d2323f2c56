// Placement moves: no point moves, the parameter maps are exact and invert, and only the kind's
// own freedoms are accepted.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <iostream>
#include <limits>

#include "analytic_carriers.h"
#include "knotmark/placement.h"

namespace knotmark {
namespace {

using testing::distance;
using testing::dot3;
using testing::point_at;
using testing::Rng;
using testing::test_seed;
using testing::uniform;

constexpr double pi = 3.141592653589793;
constexpr double eps = std::numeric_limits<double>::epsilon();

bool is_surface(CarrierKind kind) { return kind != CarrierKind::circle && kind != CarrierKind::line; }

/// A random move with the kind's freedoms: any angle, slides up to half the size (a cone's toward
/// its wider side, as the slide code does).
PlacementMove random_move(Rng& rng, const Carrier& c, double size) {
  PlacementMove m;
  if (c.kind != CarrierKind::line) m.angle = uniform(rng, -pi, pi);
  if (c.kind == CarrierKind::plane) m.in_plane = {uniform(rng, -0.5, 0.5) * size, uniform(rng, -0.5, 0.5) * size};
  if (c.kind == CarrierKind::cylinder || c.kind == CarrierKind::line) m.along_axis = uniform(rng, -0.5, 0.5) * size;
  if (c.kind == CarrierKind::cone) m.along_axis = std::copysign(uniform(rng, 0.0, 0.5) * size, c.semi_angle);
  return m;
}

/// Parameters spread over where faces of a model of `size` live.
std::array<double, 2> random_parameters(Rng& rng, CarrierKind kind, double size) {
  switch (kind) {
    case CarrierKind::plane: return {uniform(rng, -size, size), uniform(rng, -size, size)};
    case CarrierKind::cylinder:
    case CarrierKind::cone: return {uniform(rng, -2 * pi, 2 * pi), uniform(rng, -size, size)};
    case CarrierKind::sphere: return {uniform(rng, -2 * pi, 2 * pi), uniform(rng, -pi / 2, pi / 2)};
    case CarrierKind::torus: return {uniform(rng, -2 * pi, 2 * pi), uniform(rng, 0, 2 * pi)};
    case CarrierKind::circle: return {uniform(rng, -2 * pi, 2 * pi), 0.0};
    case CarrierKind::line: return {uniform(rng, -size, size), 0.0};
  }
  return {0.0, 0.0};
}

TEST(PlacementMove, NoPointMovesForAnyKindAndSize) {
  // Given random carriers of every kind in models of size 1e-3 .. 1e4 and random moves
  Rng rng(test_seed(4101));
  for (const CarrierKind kind : testing::all_kinds) {
    double worst = 0.0, worst_frame = 0.0;
    for (int trial = 0; trial < 700; ++trial) {
      const double size = std::pow(10.0, -3 + trial % 8);
      const Carrier cover = testing::random_carrier(rng, kind, size);
      const PlacementMove move = random_move(rng, cover, size);
      // When the placement is moved
      const auto moved = apply(cover, move);
      ASSERT_TRUE(moved) << moved.error().message;
      EXPECT_EQ(moved->kind, kind);
      const Frame& f = moved->frame;
      worst_frame = std::max({worst_frame, std::abs(std::hypot(f.ref[0], f.ref[1], f.ref[2]) - 1.0),
                              std::abs(dot3(f.ref, f.axis))});
      // Then every point evaluated on the new parameters is the old point, to ~1e-15 of the size
      for (int k = 0; k < 40; ++k) {
        const auto [u, v] = random_parameters(rng, kind, size);
        const Vec3 before = point_at(cover, u, v);
        Vec3 after;
        if (is_surface(kind)) {
          const Vec2 uv = (*surface_parameter_map(cover, move))({u, v});
          after = point_at(*moved, uv[0], uv[1]);
        } else {
          after = point_at(*moved, u + *curve_parameter_shift(cover, move));
        }
        worst = std::max(worst, distance(before, after) / size);
      }
    }
    std::cout << "[ measured ] kind " << static_cast<int>(kind) << ": worst point deviation " << worst
              << " x size, worst |X'|-1 or X'.Z " << worst_frame << '\n';
    EXPECT_LT(worst, 4e-15);
    EXPECT_LT(worst_frame, 4 * eps);  // a rotation of the ref rounds at about 1 ulp
  }
}

TEST(PlacementMove, ConeSlideChangesTheRadiusInOcctsConvention) {
  // Given a cone R = 2, α = 30° (OCCT: P = O + (R + v·sin α)·e(u) + v·cos α·Z)
  Carrier cone;
  cone.kind = CarrierKind::cone;
  cone.radius = 2.0;
  cone.semi_angle = pi / 6;
  // When its location slides by s = 1 along the axis
  PlacementMove move;
  move.along_axis = 1.0;
  const auto moved = apply(cone, move);
  ASSERT_TRUE(moved);
  // Then R' = R + s·tan α, the location is O + s·Z and v' = v − s / cos α
  EXPECT_NEAR(moved->radius, 2.0 + std::tan(pi / 6), 1e-15);
  EXPECT_EQ(moved->frame.location, (Vec3{0.0, 0.0, 1.0}));
  const Affine2 map = *surface_parameter_map(cone, move);
  EXPECT_TRUE(map.is_translation());
  EXPECT_NEAR(map.t[1], -1.0 / std::cos(pi / 6), 1e-15);
  EXPECT_NEAR(distance(point_at(cone, 0.7, 3.0), point_at(*moved, 0.7, 3.0 + map.t[1])), 0.0, 1e-14);
  // and a slide past the apex is refused, a slide onto it is allowed (R' = 0)
  move.along_axis = -4.0;
  EXPECT_EQ(apply(cone, move).error().code, Errc::invalid_argument);
  cone.radius = 0.0;
  move.along_axis = 0.0;
  move.angle = 1.0;
  EXPECT_TRUE(apply(cone, move));
}

TEST(PlacementMove, ParameterMapsInvert) {
  // Given the maps of plane and cone moves (on a cone u is an angle, v a length)
  Rng rng(test_seed(4102));
  double worst = 0.0;
  for (int trial = 0; trial < 2000; ++trial) {
    const double size = std::pow(10.0, -3 + trial % 8);
    const CarrierKind kind = trial % 2 == 0 ? CarrierKind::plane : CarrierKind::cone;
    const Carrier c = testing::random_carrier(rng, kind, size);
    const Affine2 map = *surface_parameter_map(c, random_move(rng, c, size));
    const double u_scale = kind == CarrierKind::plane ? size : 2 * pi;
    const Vec2 p{uniform(rng, -u_scale, u_scale), uniform(rng, -size, size)};
    // When a parameter pair is mapped and mapped back
    const Vec2 q = map.inverse()(map(p));
    // Then it returns to within a few ulps of the coordinates' scale
    worst = std::max({worst, std::abs(q[0] - p[0]) / u_scale, std::abs(q[1] - p[1]) / size});
  }
  std::cout << "[ measured ] worst |inverse(map(p)) - p| = " << worst << " x the coordinate's scale\n";
  EXPECT_LT(worst, 16 * eps);
}

TEST(PlacementMove, OnlyTheKindsOwnFreedomsAreAccepted) {
  Carrier sphere;
  sphere.kind = CarrierKind::sphere;
  sphere.radius = 1.0;
  PlacementMove slide;
  slide.along_axis = 0.1;
  EXPECT_EQ(apply(sphere, slide).error().code, Errc::invalid_argument);  // the centre is fixed
  Carrier cylinder = sphere;
  cylinder.kind = CarrierKind::cylinder;
  PlacementMove in_plane;
  in_plane.in_plane = {0.1, 0.0};
  EXPECT_EQ(apply(cylinder, in_plane).error().code, Errc::invalid_argument);
  Carrier line;
  line.kind = CarrierKind::line;
  PlacementMove turn;
  turn.angle = 0.5;
  EXPECT_EQ(apply(line, turn).error().code, Errc::invalid_argument);
  EXPECT_EQ(surface_parameter_map(line, slide).error().code, Errc::invalid_argument);
  EXPECT_EQ(curve_parameter_shift(sphere, turn).error().code, Errc::invalid_argument);
  turn.angle = std::numeric_limits<double>::infinity();
  EXPECT_EQ(apply(sphere, turn).error().code, Errc::invalid_argument);
  sphere.radius = 0.0;
  turn.angle = 0.5;
  EXPECT_EQ(apply(sphere, turn).error().code, Errc::ambiguous_frame);
}

TEST(ShiftPeriodic, BringsTheRangeStartIntoTheFirstPeriod) {
  // A face u-range [5.5, 7] shifted by −θ = −1 stays in the period
  auto r = shift_periodic({5.5, 7.0}, -1.0, two_pi);
  EXPECT_DOUBLE_EQ(r.range.lo, 4.5);
  EXPECT_DOUBLE_EQ(r.range.hi, 6.0);
  EXPECT_EQ(r.shift, -1.0);
  // [0.5, 2] shifted by −1 starts below 0: one period is added, the length is kept
  r = shift_periodic({0.5, 2.0}, -1.0, two_pi);
  EXPECT_DOUBLE_EQ(r.shift, two_pi - 1.0);
  EXPECT_GE(r.range.lo, 0.0);
  EXPECT_LT(r.range.lo, two_pi);
  EXPECT_NEAR(r.range.hi - r.range.lo, 1.5, 1e-15);
  // a full circle [t, t + 2π] and starts at and just below the window's ends
  for (const double lo : {0.0, two_pi, -1e-17, two_pi * (1 - 1e-16), 3 * two_pi + 0.25, -7.0}) {
    r = shift_periodic({lo, lo + two_pi}, 0.0, two_pi);
    EXPECT_GE(r.range.lo, 0.0) << lo;
    EXPECT_LE(r.range.lo, two_pi) << lo;  // = 2π only for a start within rounding below a period
    EXPECT_NEAR(std::remainder(r.shift, two_pi), 0.0, 1e-15) << lo;
  }
}

}  // namespace
}  // namespace knotmark
