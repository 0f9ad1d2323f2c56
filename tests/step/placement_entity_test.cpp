// Analytic carriers in the text: the view of each elementary entity and its placement, and the
// edits that move a placement, checked by reading the spliced text back.
#include "step/placement_entity.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>

#include "step/references.h"
#include "step/splice.h"
#include "step_test_support.h"

namespace knotmark::step {
namespace {

using test::make_file;
using test::scanned;

// A plane with a placement of its own, a cylinder sharing its placement with a circle, a cone
// (semi-angle in degrees), a sphere with an omitted ref, a line, and two things that are no view.
const std::string data =
    "#1=CARTESIAN_POINT('',(0.,0.,0.));\n#2=DIRECTION('',(0.,0.,1.));\n#3=DIRECTION('',(1.,0.,0.));\n"
    "#4=AXIS2_PLACEMENT_3D('plane frame',#1,#2,#3);\n#5=PLANE('',#4);\n"
    "#10=CARTESIAN_POINT('',(1.,2.,3.));\n#11=DIRECTION('',(0.,1.,0.));\n#12=DIRECTION('',(0.,0.,1.));\n"
    "#13=AXIS2_PLACEMENT_3D('',#10,#11,#12);\n#14=CYLINDRICAL_SURFACE('hole',#13,2.5);\n#15=CIRCLE('',#13,2.5);\n"
    "#20=CARTESIAN_POINT('',(0.,0.,5.));\n#21=DIRECTION('',(0.,0.,1.));\n#22=DIRECTION('',(0.,1.,0.));\n"
    "#23=AXIS2_PLACEMENT_3D('',#20,#21,#22);\n#24=CONICAL_SURFACE('',#23,4.,30.);\n"
    "#30=CARTESIAN_POINT('',(0.,0.,0.));\n#31=AXIS2_PLACEMENT_3D('',#30,$,$);\n#32=SPHERICAL_SURFACE('',#31,3.);\n"
    "#40=CARTESIAN_POINT('',(1.,1.,1.));\n#41=DIRECTION('',(1.,0.,0.));\n#42=VECTOR('',#41,10.);\n#43=LINE('',#40,#42);\n"
    "#50=CARTESIAN_POINT('',(0.,0.));\n#51=AXIS2_PLACEMENT_2D('',#50,$);\n#52=CIRCLE('',#51,1.);\n"
    "#60=( GEOMETRIC_REPRESENTATION_ITEM() PLANE(#31) REPRESENTATION_ITEM('') SURFACE() );";

/// The file after `edit`, proven to be a splice of `file`.
Part21File spliced(const Part21File& file, SpliceWriter& writer, const PlacementEdit& edit) {
  for (const auto& [id, text] : edit.replaced) EXPECT_TRUE(writer.replace(id, text)) << text;
  for (const auto& [id, text] : edit.appended) EXPECT_TRUE(writer.append(id, text)) << text;
  auto bytes = writer.write();
  EXPECT_TRUE(bytes) << bytes.error().message;
  Part21File out = scanned(*bytes);
  EXPECT_TRUE(check_splice(file, out));
  return out;
}

Carrier carrier(const Part21File& file, std::uint64_t id, double angle_factor = 1.0) {
  auto view = view_elementary(file, id);
  EXPECT_TRUE(view) << view.error().message;
  auto c = carrier_of(*view, angle_factor);
  EXPECT_TRUE(c) << c.error().message;
  return *c;
}

TEST(PlacementEntity, ViewsEveryCarrierKindAsWritten) {
  const Part21File f = scanned(make_file(data));
  auto cylinder = view_elementary(f, 14);
  ASSERT_TRUE(cylinder) << cylinder.error().message;
  EXPECT_EQ(cylinder->kind, CarrierKind::cylinder);
  EXPECT_EQ(cylinder->placement, 13u);
  EXPECT_EQ(cylinder->location, 10u);
  EXPECT_EQ(cylinder->location_xyz, (Vec3{1, 2, 3}));
  EXPECT_EQ(cylinder->axis_dir, (Vec3{0, 1, 0}));
  EXPECT_EQ(cylinder->radius, 2.5);
  EXPECT_EQ(f.text(cylinder->position_param), "#13");
  auto cone = view_elementary(f, 24);
  ASSERT_TRUE(cone);
  EXPECT_EQ(cone->semi_angle, 30.0);
  EXPECT_NEAR(carrier(f, 24, M_PI / 180).semi_angle, M_PI / 6, 1e-15);
  auto line = view_elementary(f, 43);
  ASSERT_TRUE(line);
  EXPECT_EQ(line->kind, CarrierKind::line);
  EXPECT_EQ(line->magnitude, 10.0);
  EXPECT_EQ(carrier(f, 43).frame.axis, (Vec3{1, 0, 0}));
  EXPECT_TRUE(is_elementary(f, *f.find(5)));
  EXPECT_FALSE(is_elementary(f, *f.find(60)));
  // Not a view: another type, a complex instance, a 2-D placement.
  for (std::uint64_t id : {4u, 60u, 52u}) EXPECT_FALSE(view_elementary(f, id)) << id;
  EXPECT_NE(view_elementary(f, 52).error().message.find("AXIS2_PLACEMENT_3D"), std::string::npos);
}

TEST(PlacementEntity, AnOmittedOrParallelRefCarriesNoFrame) {
  const Part21File f = scanned(make_file(data));
  auto sphere = view_elementary(f, 32);
  ASSERT_TRUE(sphere);
  EXPECT_EQ(sphere->ref, 0u);
  auto omitted = carrier_of(*sphere);
  ASSERT_FALSE(omitted);
  EXPECT_EQ(omitted.error().code, Errc::ambiguous_frame);
  ElementaryView parallel = *view_elementary(f, 14);
  parallel.ref_dir = parallel.axis_dir;
  EXPECT_EQ(carrier_of(parallel).error().code, Errc::ambiguous_frame);
  EXPECT_EQ(carrier_of(*view_elementary(f, 14), 0.0).error().code, Errc::invalid_argument);
}

TEST(PlacementEntity, AnOwnPlacementTurnsInPlace) {
  // Given a plane whose placement, point and directions nobody else uses
  const Part21File f = scanned(make_file(data));
  const References refs(f);
  const Carrier before = carrier(f, 5);
  auto moved = apply(before, {0.7, 0.0, {0.0, 0.0}});
  ASSERT_TRUE(moved) << moved.error().message;
  // When its ref is turned
  SpliceWriter writer(f);
  auto edit = move_placement(f, refs, *view_elementary(f, 5), *moved, writer);
  ASSERT_TRUE(edit) << edit.error().message;
  // Then only the ref DIRECTION is rewritten, under its own id, and reads back bit-exactly
  ASSERT_EQ(edit->replaced.size(), 1u);
  EXPECT_EQ(edit->replaced[0].first, 3u);
  EXPECT_TRUE(edit->appended.empty());
  const Part21File out = spliced(f, writer, *edit);
  const Carrier after = carrier(out, 5);
  EXPECT_EQ(after.frame.ref, moved->frame.ref);
  EXPECT_EQ(after.frame.axis, before.frame.axis);
  EXPECT_EQ(after.frame.location, before.frame.location);
}

TEST(PlacementEntity, ASharedPlacementIsLeftToItsOtherUsers) {
  // Given a cylinder sharing its placement with a circle
  const Part21File f = scanned(make_file(data));
  const References refs(f);
  auto moved = apply(carrier(f, 14), {1.1, 0.25, {0.0, 0.0}});
  ASSERT_TRUE(moved) << moved.error().message;
  SpliceWriter writer(f);
  auto edit = move_placement(f, refs, *view_elementary(f, 14), *moved, writer);
  ASSERT_TRUE(edit) << edit.error().message;
  // Then a new point, ref and placement are appended and only the cylinder points to them
  EXPECT_EQ(edit->appended.size(), 3u);
  ASSERT_EQ(edit->replaced.size(), 1u);
  EXPECT_EQ(edit->replaced[0].first, 14u);
  const Part21File out = spliced(f, writer, *edit);
  const Carrier after = carrier(out, 14);
  EXPECT_EQ(after.frame.location, moved->frame.location);
  EXPECT_EQ(after.frame.ref, moved->frame.ref);
  EXPECT_EQ(after.frame.axis, moved->frame.axis);
  EXPECT_EQ(after.radius, 2.5);
  EXPECT_EQ(out.text(*out.find(15)), f.text(*f.find(15)));
  EXPECT_EQ(view_elementary(out, 15)->placement, 13u);
  EXPECT_NE(out.text(*out.find(14)).find("'hole'"), std::string::npos);
}

TEST(PlacementEntity, AConeSlidesWithItsRadius) {
  const Part21File f = scanned(make_file(data));
  const References refs(f);
  const double degrees = M_PI / 180;
  auto moved = apply(carrier(f, 24, degrees), {0.0, 1.5, {0.0, 0.0}});
  ASSERT_TRUE(moved) << moved.error().message;
  SpliceWriter writer(f);
  auto edit = move_placement(f, refs, *view_elementary(f, 24), *moved, writer);
  ASSERT_TRUE(edit) << edit.error().message;
  const Part21File out = spliced(f, writer, *edit);
  const Carrier after = carrier(out, 24, degrees);
  EXPECT_EQ(after.radius, moved->radius);
  EXPECT_EQ(after.frame.location, moved->frame.location);
  EXPECT_EQ(view_elementary(out, 24)->semi_angle, 30.0);  // the angle stays as written
}

TEST(PlacementEntity, ALineSlidesItsPointOnly) {
  const Part21File f = scanned(make_file(data));
  const References refs(f);
  auto moved = apply(carrier(f, 43), {0.0, -2.0, {0.0, 0.0}});
  ASSERT_TRUE(moved) << moved.error().message;
  SpliceWriter writer(f);
  auto edit = move_placement(f, refs, *view_elementary(f, 43), *moved, writer);
  ASSERT_TRUE(edit) << edit.error().message;
  ASSERT_EQ(edit->replaced.size(), 1u);
  EXPECT_EQ(edit->replaced[0].first, 40u);  // the point only this line uses, in place
  const Part21File out = spliced(f, writer, *edit);
  EXPECT_EQ(view_elementary(out, 43)->location_xyz, moved->frame.location);
  EXPECT_EQ(view_elementary(out, 43)->magnitude, 10.0);
}

}  // namespace
}  // namespace knotmark::step
