// Pcurves under placement moves: the surface's parameter map on the poles (weights kept), the
// edge's parameter shift on the knots, lines and circles mapped; all commute with evaluation.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <iostream>
#include <limits>

#include "analytic_carriers.h"
#include "knotmark/placement.h"

namespace knotmark {
namespace {

using testing::point_at;
using testing::Rng;
using testing::test_seed;
using testing::uniform;
using testing::uniform_int;

constexpr double pi = 3.141592653589793;
constexpr double eps = std::numeric_limits<double>::epsilon();

Vec2 at(const Line2& l, double t) { return {l.point[0] + t * l.direction[0], l.point[1] + t * l.direction[1]}; }
Vec2 at(const Conic2& c, double t) {
  return {c.centre[0] + c.major * std::cos(t) * c.x_dir[0] + c.minor * std::sin(t) * c.y_dir[0],
          c.centre[1] + c.major * std::cos(t) * c.x_dir[1] + c.minor * std::sin(t) * c.y_dir[1]};
}
Vec2 at(const Nurbs& c, double t) {
  const std::vector<double> p = evaluate(c, t);
  return {p[0], p[1]};
}
double gap(const Vec2& a, const Vec2& b) { return std::hypot(a[0] - b[0], a[1] - b[1]); }

/// A parameter map of a plane (turn and slide) or of a cylinder (shift: u by an angle, v by a
/// length), as a move induces it.
Affine2 random_map(Rng& rng, bool rotation, double size) {
  Carrier c;
  c.kind = rotation ? CarrierKind::plane : CarrierKind::cylinder;
  c.radius = 1.0;
  PlacementMove m;
  m.angle = uniform(rng, -pi, pi);
  if (rotation) m.in_plane = {uniform(rng, -0.5, 0.5) * size, uniform(rng, -0.5, 0.5) * size};
  else m.along_axis = uniform(rng, -0.5, 0.5) * size;
  return *surface_parameter_map(c, m);
}

/// A random pcurve on an edge parameter like a circle's: a domain inside [0, 4π] of length 0.5..2π.
Nurbs random_pcurve(Rng& rng, double size) {
  const int q = uniform_int(rng, 1, 5);
  const double t0 = uniform(rng, 0.0, two_pi);
  const KnotVector kv = testing::random_knots(rng, q, {t0, t0 + uniform(rng, 0.5, two_pi)}, uniform_int(rng, 1, 5),
                                              uniform_int(rng, 1, q));
  return testing::random_curve(rng, kv, 2, uniform_int(rng, 0, 1) == 1, size, uniform(rng, -size, size));
}

TEST(TransformPcurve, CommutesWithEvaluationAndKeepsWeightsAndKnots) {
  // Given random rational pcurves and the maps of plane and cylinder moves
  Rng rng(test_seed(4201));
  double worst = 0.0;
  for (int trial = 0; trial < 1000; ++trial) {
    const double size = std::pow(10.0, -3 + trial % 8);
    const Nurbs c = random_pcurve(rng, size);
    const Affine2 map = random_map(rng, trial % 2 == 0, size);
    // When the pcurve is transformed
    const auto image = transform(c, map);
    ASSERT_TRUE(image) << image.error().message;
    // Then weights and knots are untouched and c'(t) = map(c(t))
    EXPECT_EQ(image->weights, c.weights);
    EXPECT_EQ(image->knots.knots, c.knots.knots);
    const Interval dom = c.knots.domain();
    // (relative to the coordinates' scale: a cylinder's u is an angle whatever the size)
    const double scale = size + std::hypot(map.t[0], map.t[1]);
    for (int k = 0; k <= 50; ++k) {
      const double t = dom.lo + dom.length() * k / 50.0;
      worst = std::max(worst, gap(at(*image, t), map(at(c, t))) / scale);
    }
  }
  std::cout << "[ measured ] worst |c'(t) - map(c(t))| = " << worst << " x the coordinates' scale\n";
  EXPECT_LT(worst, 1e-14);
}

TEST(TransformPcurve, PolesRoundAtMostOnceForAShiftAndAboutAnUlpForARotation) {
  // The map's own rounding, against the same map computed in long double on the same doubles
  Rng rng(test_seed(4202));
  double worst_shift = 0.0, worst_turn = 0.0;
  for (int trial = 0; trial < 20000; ++trial) {
    const bool rotation = trial % 2 == 0;
    const double size = std::pow(10.0, -3 + trial % 8);
    const Affine2 map = random_map(rng, rotation, size);
    const Vec2 p{uniform(rng, -size, size), uniform(rng, -size, size)};
    const Vec2 q = map(p);
    using L = long double;
    const L x = rotation ? L(map.m[0]) * p[0] + L(map.m[1]) * p[1] + map.t[0] : L(p[0]) + map.t[0];
    const L y = rotation ? L(map.m[2]) * p[0] + L(map.m[3]) * p[1] + map.t[1] : L(p[1]) + map.t[1];
    // in ulps of the result (shift) and of the largest term (rotation)
    const double scale_x = rotation ? std::max({std::abs(p[0]), std::abs(p[1]), std::abs(map.t[0])}) : std::abs(double(x));
    const double scale_y = rotation ? std::max({std::abs(p[0]), std::abs(p[1]), std::abs(map.t[1])}) : std::abs(double(y));
    const double ex = double(std::abs(L(q[0]) - x)) / (eps * scale_x), ey = double(std::abs(L(q[1]) - y)) / (eps * scale_y);
    (rotation ? worst_turn : worst_shift) = std::max({rotation ? worst_turn : worst_shift, ex, ey});
  }
  std::cout << "[ measured ] shift rounds by " << worst_shift << " eps of the result, rotation by " << worst_turn
            << " eps of its largest term\n";
  EXPECT_LE(worst_shift, 0.5);  // one correctly rounded addition
  EXPECT_LE(worst_turn, 3.0);   // two products and two sums
}

TEST(TransformPcurve, LinesAndCirclesCommuteWithEvaluation) {
  Rng rng(test_seed(4203));
  double worst = 0.0;
  for (int trial = 0; trial < 1000; ++trial) {
    const double size = std::pow(10.0, -3 + trial % 8);
    const Affine2 map = random_map(rng, trial % 2 == 0, size);
    const double a = uniform(rng, -pi, pi);
    const Line2 line{{uniform(rng, -size, size), uniform(rng, -size, size)}, {std::cos(a), std::sin(a)}};
    const double sense = trial % 3 == 0 ? -1.0 : 1.0;  // a conic pcurve may run either way
    const Conic2 conic{{uniform(rng, -size, size), uniform(rng, -size, size)},
                       {std::cos(a), std::sin(a)},
                       {-sense * std::sin(a), sense * std::cos(a)},
                       size * uniform(rng, 0.01, 0.5),
                       size * uniform(rng, 0.01, 0.5)};
    const auto line2 = transform(line, map);
    const auto conic2 = transform(conic, map);
    ASSERT_TRUE(line2 && conic2);
    const double scale = size + std::hypot(map.t[0], map.t[1]);
    for (int k = 0; k <= 20; ++k) {
      const double t = uniform(rng, -2 * pi, 2 * pi);
      worst = std::max(worst, gap(at(*line2, t * size), map(at(line, t * size))) / scale);
      worst = std::max(worst, gap(at(*conic2, t), map(at(conic, t))) / scale);
    }
  }
  std::cout << "[ measured ] lines and conics: worst " << worst << " x the coordinates' scale\n";
  EXPECT_LT(worst, 1e-14);
  // a conic keeps its radii and a line its arc-length parameter only under a rigid map
  Affine2 stretch;
  stretch.m = {2.0, 0.0, 0.0, 1.0};
  EXPECT_EQ(transform(Conic2{}, stretch).error().code, Errc::invalid_argument);
  EXPECT_EQ(transform(Line2{}, stretch).error().code, Errc::invalid_argument);
}

TEST(ShiftParameter, CommutesWithEvaluation) {
  // Given pcurves on a circle edge's parameter (an angle) and the edge's shift t' = t + δ
  Rng rng(test_seed(4204));
  double worst_bspline = 0.0, worst_line = 0.0, worst_circle = 0.0;
  for (int trial = 0; trial < 1000; ++trial) {
    const double size = std::pow(10.0, -3 + trial % 8);
    const Nurbs c = random_pcurve(rng, size);
    const double shift = uniform(rng, -2 * pi, 2 * pi);
    const Line2 line{{uniform(rng, -size, size), uniform(rng, -size, size)}, {0.6, 0.8}};
    const Conic2 circle{{0.0, 0.0}, {0.8, -0.6}, {-0.6, -0.8}, size, size};  // clockwise
    // When they are shifted
    const auto c2 = shift_parameter(c, shift);
    const auto circle2 = shift_parameter(circle, shift);
    ASSERT_TRUE(c2 && circle2);
    EXPECT_EQ(c2->poles, c.poles);
    EXPECT_EQ(c2->weights, c.weights);
    const Line2 line2 = shift_parameter(line, shift);
    // Then c'(t + δ) = c(t), up to the rounding of t + δ times the curve's speed (a line with a unit
    // direction on an angle parameter lives on coordinates of the angle's scale)
    const Interval dom = c.knots.domain();
    for (int k = 0; k <= 40; ++k) {
      const double t = dom.lo + dom.length() * k / 40.0;
      worst_bspline = std::max(worst_bspline, gap(at(*c2, t + shift), at(c, t)) / size);
      worst_line = std::max(worst_line, gap(at(line2, t + shift), at(line, t)) / (size + 4 * pi));
      worst_circle = std::max(worst_circle, gap(at(*circle2, t + shift), at(circle, t)) / size);
    }
  }
  std::cout << "[ measured ] shifted pcurves: B-spline " << worst_bspline << " x size, line " << worst_line
            << " x its scale, circle " << worst_circle << " x size\n";
  EXPECT_LT(worst_bspline, 1e-13);
  EXPECT_LT(worst_line, 1e-15);
  EXPECT_LT(worst_circle, 1e-14);
}

TEST(ShiftParameter, RefusesWhatHasNoExactImage) {
  const Conic2 ellipse{{0.0, 0.0}, {1.0, 0.0}, {0.0, 1.0}, 2.0, 1.0};
  EXPECT_EQ(shift_parameter(ellipse, 0.5).error().code, Errc::invalid_argument);
  // knots 1e-20 apart collapse when shifted by 1
  Nurbs c;
  c.knots = {1, {0.0, 1e-20, 1.0}, {2, 1, 2}};
  c.dim = 2;
  c.poles = {0, 0, 1, 1, 2, 0};
  c.weights = {1, 1, 1};
  ASSERT_TRUE(shift_parameter(c, 0.0));
  EXPECT_EQ(shift_parameter(c, 1.0).error().code, Errc::invalid_argument);
  c.dim = 3;
  EXPECT_EQ(transform(c, Affine2{}).error().code, Errc::invalid_argument);
}

TEST(PcurveOnMovedCarriers, CircleEdgeOnAPlaneAndASeamLineOnACylinderFollowExactly) {
  Rng rng(test_seed(4205));
  double worst = 0.0;
  for (int trial = 0; trial < 500; ++trial) {
    const double size = std::pow(10.0, -3 + trial % 8);
    // Given a plane and a circle edge on it (axis along or against the normal), with the circle's
    // pcurve a 2-D circle in the plane's (u, v)
    Carrier plane = testing::random_carrier(rng, CarrierKind::plane, size);
    Carrier circle = testing::random_carrier(rng, CarrierKind::circle, size);
    const Vec3 py = plane.frame.y();
    const double sense = trial % 2 == 0 ? 1.0 : -1.0;
    circle.frame.axis = testing::scale(sense, plane.frame.axis);
    const double a = uniform(rng, -pi, pi);
    circle.frame.ref = testing::add(testing::scale(std::cos(a), plane.frame.ref), testing::scale(std::sin(a), py));
    const Vec2 centre{uniform(rng, -size, size), uniform(rng, -size, size)};
    circle.frame.location = point_at(plane, centre[0], centre[1]);
    const Vec3 cy = circle.frame.y();
    const Conic2 pcurve{centre,
                        {testing::dot3(circle.frame.ref, plane.frame.ref), testing::dot3(circle.frame.ref, py)},
                        {testing::dot3(cy, plane.frame.ref), testing::dot3(cy, py)},
                        circle.radius,
                        circle.radius};
    // When both placements are moved
    PlacementMove pm, cm;
    pm.angle = uniform(rng, -pi, pi);
    pm.in_plane = {uniform(rng, 0.03, 0.5) * size, uniform(rng, 0.03, 0.5) * size};
    cm.angle = uniform(rng, -pi, pi);
    const Carrier plane2 = *apply(plane, pm), circle2 = *apply(circle, cm);
    const double shift = *curve_parameter_shift(circle, cm);
    const auto pcurve2 = shift_parameter(*transform(pcurve, *surface_parameter_map(plane, pm)), shift);
    ASSERT_TRUE(pcurve2);
    // Then the new pcurve on the new plane traces the new circle on the same new parameter
    for (int k = 0; k < 30; ++k) {
      const double t = uniform(rng, 0.0, two_pi);
      const Vec2 uv = at(*pcurve2, t + shift);
      worst = std::max(worst, testing::distance(point_at(plane2, uv[0], uv[1]), point_at(circle2, t + shift)) / size);
      worst = std::max(worst, testing::distance(point_at(circle2, t + shift), point_at(circle, t)) / size);
    }

    // Given a cylinder and a seam line on it at u = 0 and u = 2π, edge parameter t along the axis
    const Carrier cyl = testing::random_carrier(rng, CarrierKind::cylinder, size);
    Carrier seam;
    seam.kind = CarrierKind::line;
    const double v0 = uniform(rng, -size, size);
    seam.frame.location = point_at(cyl, 0.0, v0);
    seam.frame.axis = cyl.frame.axis;
    const Line2 first{{0.0, v0}, {0.0, 1.0}}, second{{two_pi, v0}, {0.0, 1.0}};
    // When the cylinder turns and slides and the line's point slides
    PlacementMove ym, lm;
    ym.angle = uniform(rng, -pi, pi);
    ym.along_axis = uniform(rng, -0.5, 0.5) * size;
    lm.along_axis = uniform(rng, -0.5, 0.5) * size;
    const Carrier cyl2 = *apply(cyl, ym), seam2 = *apply(seam, lm);
    const Affine2 map = *surface_parameter_map(cyl, ym);
    const double s = *curve_parameter_shift(seam, lm);
    // Then the line stays where it was and both seam pcurves move
    for (const Line2& pc : {first, second}) {
      const Line2 pc2 = shift_parameter(*transform(pc, map), s);
      for (int k = 0; k < 10; ++k) {
        const double t = uniform(rng, -size, size);
        const Vec2 uv = at(pc2, t + s);
        worst = std::max(worst, testing::distance(point_at(cyl2, uv[0], uv[1]), point_at(seam2, t + s)) / size);
        worst = std::max(worst, testing::distance(point_at(seam2, t + s), point_at(seam, t)) / size);
      }
    }
  }
  std::cout << "[ measured ] pcurves on moved carriers: worst " << worst << " x size\n";
  EXPECT_LT(worst, 1e-14);
}

}  // namespace
}  // namespace knotmark
