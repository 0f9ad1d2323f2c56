// Frames of placements: normalised and projected as a reader does, degenerate ones refused.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "analytic_carriers.h"
#include "knotmark/placement.h"

namespace knotmark {
namespace {

using testing::cross3;
using testing::dot3;

TEST(MakeFrame, NormalisesTheAxisAndProjectsTheRefLikeAReader) {
  // Given a placement written with 6 digits: slightly off unit and off orthogonal
  const Vec3 axis{0.0, 0.6, 0.800001}, ref{1.0, 0.0, 0.0000004};
  // When it is read as a frame
  const auto frame = make_frame({1.0, 2.0, 3.0}, axis, ref);
  // Then axis and ref are unit and orthogonal, and Y = Z × X completes a right-handed frame
  ASSERT_TRUE(frame) << frame.error().message;
  EXPECT_NEAR(std::hypot(frame->axis[0], frame->axis[1], frame->axis[2]), 1.0, 1e-15);
  EXPECT_NEAR(std::hypot(frame->ref[0], frame->ref[1], frame->ref[2]), 1.0, 1e-15);
  EXPECT_NEAR(dot3(frame->axis, frame->ref), 0.0, 1e-16);
  const Vec3 y = frame->y();
  EXPECT_NEAR(dot3(cross3(frame->ref, y), frame->axis), 1.0, 1e-15);  // det [X Y Z] = +1
  EXPECT_EQ(frame->location, (Vec3{1.0, 2.0, 3.0}));
}

TEST(MakeFrame, AFrameAReaderWouldRewriteIsAmbiguous) {
  const Vec3 o{0.0, 0.0, 0.0}, z{0.0, 0.0, 1.0}, x{1.0, 0.0, 0.0};
  // zero vectors, a ref parallel (or antiparallel) to the axis, off-unit or off-orthogonal directions
  EXPECT_EQ(make_frame(o, {0.0, 0.0, 0.0}, x).error().code, Errc::ambiguous_frame);
  EXPECT_EQ(make_frame(o, z, {0.0, 0.0, 0.0}).error().code, Errc::ambiguous_frame);
  EXPECT_EQ(make_frame(o, z, z).error().code, Errc::ambiguous_frame);
  EXPECT_EQ(make_frame(o, z, {0.0, 0.0, -1.0}).error().code, Errc::ambiguous_frame);
  EXPECT_EQ(make_frame(o, {0.0, 0.0, 2.0}, x).error().code, Errc::ambiguous_frame);
  EXPECT_EQ(make_frame(o, z, {0.5, 0.0, 0.0}).error().code, Errc::ambiguous_frame);
  EXPECT_EQ(make_frame(o, z, {std::sqrt(0.5), 0.0, std::sqrt(0.5)}).error().code, Errc::ambiguous_frame);
  EXPECT_EQ(make_frame(o, z, {1.0, 0.0, 2e-4}).error().code, Errc::ambiguous_frame);
  // a non-finite coordinate is not a placement at all
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(make_frame({nan, 0.0, 0.0}, z, x).error().code, Errc::invalid_argument);
  EXPECT_EQ(make_frame(o, z, {1.0, std::numeric_limits<double>::infinity(), 0.0}).error().code,
            Errc::invalid_argument);
  // the tolerances' edge: 5-digit directions pass
  EXPECT_TRUE(make_frame(o, {0.0, 0.0, 1.00001}, {0.99999, 0.0, 0.00001}));
}

TEST(ValidateCarrier, DegenerateShapesCarryNoSlot) {
  Carrier c;
  c.kind = CarrierKind::cylinder;
  c.radius = 0.0;
  EXPECT_EQ(validate(c).error().code, Errc::ambiguous_frame);
  c.radius = -1.0;
  EXPECT_EQ(validate(c).error().code, Errc::ambiguous_frame);
  c.radius = 1.0;
  EXPECT_TRUE(validate(c));
  c.frame.ref = {0.0, 0.0, 1.0};  // parallel to the axis
  EXPECT_EQ(validate(c).error().code, Errc::ambiguous_frame);

  Carrier torus;
  torus.kind = CarrierKind::torus;
  torus.radius = 1.0;
  torus.minor_radius = 1.0;  // a horn torus: minor ≥ major
  EXPECT_EQ(validate(torus).error().code, Errc::ambiguous_frame);

  Carrier cone;
  cone.kind = CarrierKind::cone;
  cone.radius = 0.0;  // the apex at the location is a valid cone
  cone.semi_angle = 0.3;
  EXPECT_TRUE(validate(cone));
  cone.semi_angle = 0.0;
  EXPECT_EQ(validate(cone).error().code, Errc::ambiguous_frame);
  cone.semi_angle = 1.5707963267948966;
  EXPECT_EQ(validate(cone).error().code, Errc::ambiguous_frame);

  Carrier line;
  line.kind = CarrierKind::line;
  line.frame.ref = {0.0, 0.0, 0.0};  // a line has no ref: not checked
  EXPECT_TRUE(validate(line));
  line.frame.axis = {0.0, 0.0, 0.0};
  EXPECT_EQ(validate(line).error().code, Errc::ambiguous_frame);
}

}  // namespace
}  // namespace knotmark
