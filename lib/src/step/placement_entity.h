#pragma once
// Typed views of the elementary entities an analytic carrier is (PLANE, CYLINDRICAL_SURFACE,
// CONICAL_SURFACE, SPHERICAL_SURFACE, TOROIDAL_SURFACE, CIRCLE, LINE) with their placement as
// written, and the text that moves a placement inside the carrier's symmetry. No OCCT header.
//
// Recognised (simple instances only; a complex instance has no view, so no slot):
//   PLANE(name, position)                 CYLINDRICAL_SURFACE(name, position, radius)
//   CONICAL_SURFACE(name, position, radius, semi_angle)   SPHERICAL_SURFACE(name, position, radius)
//   TOROIDAL_SURFACE(name, position, major, minor)        CIRCLE(name, position, radius)
//   LINE(name, point, VECTOR(name, DIRECTION, magnitude))
//   position = AXIS2_PLACEMENT_3D(name, CARTESIAN_POINT, axis or $, ref_direction or $)

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "knotmark/placement.h"
#include "knotmark/result.h"
#include "step/part21.h"

namespace knotmark::step {

class References;
class SpliceWriter;

/// One elementary entity and its placement, values as written (lengths in the file's unit,
/// angles in its plane angle unit). A line's point and unit direction stand in location and axis.
struct ElementaryView {
  std::uint64_t id = 0;
  CarrierKind kind = CarrierKind::plane;
  std::uint64_t placement = 0;  ///< AXIS2_PLACEMENT_3D (a line: its VECTOR)
  std::uint64_t location = 0;   ///< CARTESIAN_POINT
  std::uint64_t axis = 0;       ///< DIRECTION; 0 when omitted ($: the reader takes Z)
  std::uint64_t ref = 0;        ///< DIRECTION; 0 when omitted ($: the reader takes one normal to the axis)
  Vec3 location_xyz{}, axis_dir{0, 0, 1}, ref_dir{1, 0, 0};  ///< axis_dir, ref_dir as written, not normalised
  double radius = 0.0;        ///< cylinder, cone (at the location), sphere, circle; torus major
  double minor_radius = 0.0;  ///< torus
  double semi_angle = 0.0;    ///< cone, in the file's plane angle unit
  double magnitude = 0.0;     ///< line: its VECTOR's magnitude
  ByteRange position_param;   ///< the reference a move rewrites in the carrier's own instance: its
                              ///< placement (a line: its point)
  ByteRange radius_param;     ///< the text of the radius (cylinder, cone, sphere, circle)
};

/// True if the instance is a simple instance of one of the seven carrier types.
bool is_elementary(const Part21File& file, const InstanceRecord& instance);

/// The view of instance `id`. Errors: parse_error, "not an elementary entity" for other types
/// (and complex instances), else naming the id and what is malformed (a 2-D placement, a
/// reference of the wrong type, a non-finite value).
[[nodiscard]] Result<ElementaryView> view_elementary(const Part21File& file, std::uint64_t id);

/// The carrier a reader builds from the view: `angle_factor` converts the file's plane angle unit
/// to radians (1 for radians, π/180 for degrees). An omitted ref is ambiguous here (its reader's
/// choice is an implementation detail), so is any frame make_frame refuses. Errors: as
/// make_frame and validate (ambiguous_frame), invalid_argument (a bad angle factor).
[[nodiscard]] Result<Carrier> carrier_of(const ElementaryView& view, double angle_factor = 1.0);

/// The edits that put carrier `view` on `moved` (the same kind, a move of carrier_of(view)): a
/// value the reader would read as before keeps its instance; a new CARTESIAN_POINT or DIRECTION
/// is written in place where only this carrier's placement uses it, else appended, with a new
/// placement where the old one is shared; a cone's radius in its own instance. Reals are written
/// to read back bit-exactly, and a new direction is the moved frame's unit vector.
struct PlacementEdit {
  std::vector<std::pair<std::uint64_t, std::string>> replaced;  ///< id, whole new instance text
  std::vector<std::pair<std::uint64_t, std::string>> appended;  ///< under ids reserved from `writer`
};
/// Errors: invalid_argument (another kind, a line turned, non-finite values), and carrier_of's.
[[nodiscard]] Result<PlacementEdit> move_placement(const Part21File& file, const References& refs,
                                                   const ElementaryView& view, const Carrier& moved,
                                                   SpliceWriter& writer);

}  // namespace knotmark::step
