#include "step/placement_entity.h"

#include <cmath>
#include <string>
#include <tuple>

#include "step/bspline_entity.h"
#include "step/references.h"
#include "step/splice.h"

namespace knotmark::step {
namespace {

struct TypeInfo {
  std::string_view name;
  CarrierKind kind;
  std::size_t params;  ///< attribute count, name included
};
constexpr TypeInfo types[] = {
    {"PLANE", CarrierKind::plane, 2},          {"CYLINDRICAL_SURFACE", CarrierKind::cylinder, 3},
    {"CONICAL_SURFACE", CarrierKind::cone, 4}, {"SPHERICAL_SURFACE", CarrierKind::sphere, 3},
    {"TOROIDAL_SURFACE", CarrierKind::torus, 4}, {"CIRCLE", CarrierKind::circle, 3},
    {"LINE", CarrierKind::line, 3},
};

const TypeInfo* type_of(std::string_view name) {
  for (const TypeInfo& t : types)
    if (t.name == name) return &t;
  return nullptr;
}

Unexpected malformed(std::uint64_t id, const std::string& what) {
  return fail(Errc::parse_error, "#" + std::to_string(id) + ": " + what);
}

bool finite_real(const Param& p, double& out) {
  if (p.kind != Param::Kind::real && p.kind != Param::Kind::integer) return false;
  out = p.real;
  return std::isfinite(out);
}

/// The three coordinates of a CARTESIAN_POINT or DIRECTION, finite. Errors: parse_error.
Result<Vec3> vec3_of(const Part21File& file, std::uint64_t owner, std::uint64_t id, std::string_view type) {
  const InstanceRecord* inst = file.find(id);
  if (!inst || file.type_name(*inst) != type)
    return malformed(owner, "#" + std::to_string(id) + " is not a " + std::string(type));
  auto coords = point_coordinates(file, id);
  if (!coords) return Unexpected(coords.error());
  if (coords->size() != 3) return malformed(owner, "#" + std::to_string(id) + " is not 3-D");
  for (double c : *coords)
    if (!std::isfinite(c)) return malformed(owner, "#" + std::to_string(id) + " has a non-finite coordinate");
  return Vec3{(*coords)[0], (*coords)[1], (*coords)[2]};
}

/// Reads an AXIS2_PLACEMENT_3D into the view. Errors: parse_error.
Result<void> read_placement(const Part21File& file, std::uint64_t placement, ElementaryView& v) {
  auto parsed = parse_typed(file, placement, "AXIS2_PLACEMENT_3D");
  if (!parsed) return malformed(v.id, "its position #" + std::to_string(placement) + " is not an AXIS2_PLACEMENT_3D");
  const std::vector<Param>& p = parsed->records[0].params;
  if (p.size() != 4 || p[1].kind != Param::Kind::ref) return malformed(placement, "malformed AXIS2_PLACEMENT_3D");
  v.placement = placement;
  v.location = p[1].ref;
  auto location = vec3_of(file, placement, v.location, "CARTESIAN_POINT");
  if (!location) return Unexpected(location.error());
  v.location_xyz = *location;
  for (auto [param, id, dir] : {std::tuple{&p[2], &v.axis, &v.axis_dir}, std::tuple{&p[3], &v.ref, &v.ref_dir}}) {
    if (param->kind == Param::Kind::omitted) continue;
    if (param->kind != Param::Kind::ref) return malformed(placement, "a direction that is neither a reference nor $");
    *id = param->ref;
    auto d = vec3_of(file, placement, *id, "DIRECTION");
    if (!d) return Unexpected(d.error());
    *dir = *d;
  }
  return {};
}

/// Reads a LINE's point and VECTOR into the view. Errors: parse_error.
Result<void> read_line(const Part21File& file, const std::vector<Param>& p, ElementaryView& v) {
  if (p[1].kind != Param::Kind::ref || p[2].kind != Param::Kind::ref) return malformed(v.id, "malformed LINE");
  v.location = p[1].ref;
  auto point = vec3_of(file, v.id, v.location, "CARTESIAN_POINT");
  if (!point) return Unexpected(point.error());
  v.location_xyz = *point;
  auto vector = parse_typed(file, p[2].ref, "VECTOR");
  if (!vector) return malformed(v.id, "#" + std::to_string(p[2].ref) + " is not a VECTOR");
  const std::vector<Param>& q = vector->records[0].params;
  if (q.size() != 3 || q[1].kind != Param::Kind::ref || !finite_real(q[2], v.magnitude))
    return malformed(p[2].ref, "malformed VECTOR");
  v.placement = p[2].ref;
  v.axis = q[1].ref;
  auto dir = vec3_of(file, p[2].ref, v.axis, "DIRECTION");
  if (!dir) return Unexpected(dir.error());
  v.axis_dir = *dir;
  v.position_param = p[1].text;
  return {};
}

/// `#id = TYPE('',(x,y,z));` in the file's newline-free form.
std::string vec3_text(std::uint64_t id, std::string_view type, const Vec3& v) {
  return "#" + std::to_string(id) + "=" + std::string(type) + "('',(" + format_real(v[0]) + "," + format_real(v[1]) +
         "," + format_real(v[2]) + "));";
}

/// `text`, an instance's text that starts at file offset `start`, with the file bytes `range`
/// in it replaced by `with`.
std::string replaced(std::string text, std::size_t start, ByteRange range, const std::string& with) {
  return text.replace(range.begin - start, range.size(), with);
}

}  // namespace

bool is_elementary(const Part21File& file, const InstanceRecord& instance) {
  return !instance.complex && type_of(file.type_name(instance)) != nullptr;
}

Result<ElementaryView> view_elementary(const Part21File& file, std::uint64_t id) {
  const InstanceRecord* inst = file.find(id);
  if (!inst) return fail(Errc::parse_error, "no instance #" + std::to_string(id));
  const TypeInfo* type = inst->complex ? nullptr : type_of(file.type_name(*inst));
  if (!type) return fail(Errc::parse_error, "not an elementary entity: #" + std::to_string(id));
  auto parsed = parse_instance(file, *inst);
  if (!parsed) return Unexpected(parsed.error());
  const std::vector<Param>& p = parsed->records[0].params;
  if (p.size() != type->params) return malformed(id, "malformed " + std::string(type->name));
  ElementaryView v;
  v.id = id;
  v.kind = type->kind;
  if (v.kind == CarrierKind::line) {
    if (auto ok = read_line(file, p, v); !ok) return Unexpected(ok.error());
    return v;
  }
  if (p[1].kind != Param::Kind::ref) return malformed(id, "its position is not a reference");
  v.position_param = p[1].text;
  if (auto ok = read_placement(file, p[1].ref, v); !ok) return Unexpected(ok.error());
  if (type->params >= 3) {
    if (!finite_real(p[2], v.radius)) return malformed(id, "a radius that is not a finite real");
    v.radius_param = p[2].text;
  }
  if (v.kind == CarrierKind::cone && !finite_real(p[3], v.semi_angle)) return malformed(id, "a semi-angle that is not a finite real");
  if (v.kind == CarrierKind::torus && !finite_real(p[3], v.minor_radius)) return malformed(id, "a minor radius that is not a finite real");
  return v;
}

namespace {

/// The frame a reader builds from the placement as written. A line has no ref: any unit vector
/// normal to its direction makes a valid frame for it. Errors: ambiguous_frame.
Result<Frame> written_frame(const ElementaryView& view) {
  if (view.kind == CarrierKind::line) {
    const Vec3& d = view.axis_dir;
    const Vec3 normal = std::abs(d[0]) <= std::abs(d[1]) && std::abs(d[0]) <= std::abs(d[2]) ? Vec3{0, -d[2], d[1]}
                        : std::abs(d[1]) <= std::abs(d[2])                                  ? Vec3{-d[2], 0, d[0]}
                                                                                            : Vec3{-d[1], d[0], 0};
    return make_frame(view.location_xyz, d, normal);
  }
  if (view.ref == 0)
    return fail(Errc::ambiguous_frame, "#" + std::to_string(view.id) + ": no ref_direction (the reader picks one)");
  return make_frame(view.location_xyz, view.axis_dir, view.ref_dir);
}

}  // namespace

Result<Carrier> carrier_of(const ElementaryView& view, double angle_factor) {
  if (!std::isfinite(angle_factor) || !(angle_factor > 0))
    return fail(Errc::invalid_argument, "the plane angle unit factor must be finite and positive");
  auto frame = written_frame(view);
  if (!frame) return Unexpected(frame.error());
  Carrier c{view.kind, *frame, view.radius, view.minor_radius, view.semi_angle * angle_factor};
  if (auto ok = validate(c); !ok) return Unexpected(ok.error());
  return c;
}

Result<PlacementEdit> move_placement(const Part21File& file, const References& refs, const ElementaryView& view,
                                     const Carrier& moved, SpliceWriter& writer) {
  if (moved.kind != view.kind) return fail(Errc::invalid_argument, "a move keeps the carrier's kind");
  const InstanceRecord* carrier = file.find(view.id);
  if (!carrier) return fail(Errc::invalid_argument, "no instance #" + std::to_string(view.id));
  auto written = written_frame(view);
  if (!written) return Unexpected(written.error());
  for (const Vec3* v : {&moved.frame.location, &moved.frame.axis, &moved.frame.ref})
    for (double x : *v)
      if (!std::isfinite(x)) return fail(Errc::invalid_argument, "a moved placement with a non-finite value");
  if (!std::isfinite(moved.radius)) return fail(Errc::invalid_argument, "a moved carrier with a non-finite radius");

  auto only_user = [&](std::uint64_t id, std::uint64_t user) {
    const auto& users = refs.referrers(id);
    return users.size() == 1 && users.front() == user;
  };
  // Whose points and directions may be rewritten in place: a line's own, or those of a placement
  // that only this carrier uses.
  const std::uint64_t owner = view.kind == CarrierKind::line ? view.id : view.placement;
  const bool own_placement = view.kind == CarrierKind::line || only_user(view.placement, view.id);
  PlacementEdit edit;
  // A value the reader would read as before keeps its instance (a turn keeps the axis, a slide
  // the ref); a new one is written in place where only its owner uses it, else appended.
  auto value_id = [&](std::uint64_t old_id, bool unchanged, const Vec3& value, std::string_view type) {
    if (unchanged) return old_id;
    if (own_placement && only_user(old_id, owner)) {
      edit.replaced.emplace_back(old_id, vec3_text(old_id, type, value));
      return old_id;
    }
    const std::uint64_t id = writer.reserve_id();
    edit.appended.emplace_back(id, vec3_text(id, type, value));
    return id;
  };
  const std::uint64_t location = value_id(view.location, moved.frame.location == view.location_xyz,
                                          moved.frame.location, "CARTESIAN_POINT");
  if (view.kind == CarrierKind::line) {
    if (moved.frame.axis != written->axis) return fail(Errc::invalid_argument, "a line's move keeps its direction");
    if (location != view.location)
      edit.replaced.emplace_back(view.id, replaced(std::string(file.text(*carrier)), carrier->text.begin,
                                                   view.position_param, "#" + std::to_string(location)));
    return edit;
  }
  const std::uint64_t axis = value_id(view.axis, moved.frame.axis == written->axis, moved.frame.axis, "DIRECTION");
  const std::uint64_t ref = value_id(view.ref, moved.frame.ref == written->ref, moved.frame.ref, "DIRECTION");

  std::uint64_t placement = view.placement;
  if (location != view.location || axis != view.axis || ref != view.ref) {
    auto parsed = parse_typed(file, view.placement, "AXIS2_PLACEMENT_3D");
    if (!parsed) return Unexpected(parsed.error());
    const std::string name(file.text(parsed->records[0].params[0].text));
    auto id_text = [](std::uint64_t id) { return id == 0 ? std::string("$") : "#" + std::to_string(id); };
    if (!own_placement) placement = writer.reserve_id();
    std::string text = "#" + std::to_string(placement) + "=AXIS2_PLACEMENT_3D(" + name + "," + id_text(location) + "," +
                       id_text(axis) + "," + id_text(ref) + ");";
    (own_placement ? edit.replaced : edit.appended).emplace_back(placement, std::move(text));
  }
  const bool radius_changed = view.kind == CarrierKind::cone && moved.radius != view.radius;
  if (placement != view.placement || radius_changed) {
    // The radius follows the position in the instance: replace it first, offsets before it stay.
    std::string text(file.text(*carrier));
    const std::size_t start = carrier->text.begin;
    if (radius_changed) text = replaced(std::move(text), start, view.radius_param, format_real(moved.radius));
    if (placement != view.placement)
      text = replaced(std::move(text), start, view.position_param, "#" + std::to_string(placement));
    edit.replaced.emplace_back(view.id, std::move(text));
  }
  return edit;
}

}  // namespace knotmark::step
