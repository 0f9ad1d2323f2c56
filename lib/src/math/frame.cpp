// Frames of placements, read as OCCT's STEP reader reads an AXIS2_PLACEMENT_3D: the axis is
// normalised and the ref direction projected onto the plane normal to it; Y = Z × X is derived.
// A placement that needs more than rounding to become orthonormal is ambiguous (no slot).
#include <cmath>
#include <string>

#include "knotmark/placement.h"
#include "vec.h"

namespace knotmark {

using namespace detail;  // vector arithmetic on Vec3

Vec3 Frame::y() const noexcept { return cross(axis, ref); }

Result<Frame> make_frame(const Vec3& location, const Vec3& axis, const Vec3& ref_direction) {
  if (!detail::finite(location) || !detail::finite(axis) || !detail::finite(ref_direction))
    return fail(Errc::invalid_argument, "placement with a non-finite coordinate");
  const double axis_length = norm(axis), ref_length = norm(ref_direction);
  if (!(std::abs(axis_length - 1.0) <= frame_unit_tolerance))
    return fail(Errc::ambiguous_frame, "axis of length " + std::to_string(axis_length) + " is not a unit direction");
  if (!(std::abs(ref_length - 1.0) <= frame_unit_tolerance))
    return fail(Errc::ambiguous_frame,
                "ref direction of length " + std::to_string(ref_length) + " is not a unit direction");
  Frame frame;
  frame.location = location;
  frame.axis = (1.0 / axis_length) * axis;
  const Vec3 x = (1.0 / ref_length) * ref_direction;
  const double cosine = dot(frame.axis, x);
  if (!(std::abs(cosine) <= frame_orthogonality_tolerance))
    return fail(Errc::ambiguous_frame, "ref direction not orthogonal to the axis (cosine " + std::to_string(cosine) + ")");
  const Vec3 projected = x - cosine * frame.axis;
  frame.ref = (1.0 / norm(projected)) * projected;
  return frame;
}

}  // namespace knotmark
