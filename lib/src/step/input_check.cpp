#include "step/input_check.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "step/bspline_entity.h"

namespace knotmark::step {
namespace {

using Kind = Param::Kind;

/// Geom_BSplineCurve::MaxDegree() and Geom_BSplineSurface::MaxDegree() of OCCT 7.6.
constexpr int occt_max_degree = 25;

Unexpected refuse(std::uint64_t id, const std::string& what) {
  return fail(Errc::parse_error, "entity #" + std::to_string(id) + ": " + what);
}

// Entity types a reference may name where OCCT needs one, and how messages name them. A target is
// of a type when it is a simple instance of it or a complex instance with a record of that name.
struct TypeSet {
  std::string_view name;
  std::span<const std::string_view> types;  ///< empty: any type
};
constexpr std::array<std::string_view, 1> cartesian_point_types = {"CARTESIAN_POINT"};
constexpr std::array<std::string_view, 4> point_types = {"CARTESIAN_POINT", "POINT_ON_CURVE", "POINT_ON_SURFACE", "POINT_REPLICA"};
constexpr std::array<std::string_view, 1> direction_types = {"DIRECTION"};
constexpr std::array<std::string_view, 1> vector_types = {"VECTOR"};
constexpr std::array<std::string_view, 3> loop_types = {"EDGE_LOOP", "VERTEX_LOOP", "POLY_LOOP"};
constexpr std::array<std::string_view, 2> face_bound_types = {"FACE_BOUND", "FACE_OUTER_BOUND"};
constexpr std::array<std::string_view, 17> curve_types = {
    "LINE", "CIRCLE", "ELLIPSE", "HYPERBOLA", "PARABOLA", "POLYLINE", "TRIMMED_CURVE", "COMPOSITE_CURVE",
    "OFFSET_CURVE_2D", "OFFSET_CURVE_3D", "B_SPLINE_CURVE", "B_SPLINE_CURVE_WITH_KNOTS", "BEZIER_CURVE",
    "UNIFORM_CURVE", "QUASI_UNIFORM_CURVE", "SURFACE_CURVE", "SEAM_CURVE"};
constexpr TypeSet cartesian_point{"a CARTESIAN_POINT", cartesian_point_types};
constexpr TypeSet point{"a point (CARTESIAN_POINT, POINT_ON_CURVE, POINT_ON_SURFACE, POINT_REPLICA)", point_types};
constexpr TypeSet direction{"a DIRECTION", direction_types};
constexpr TypeSet vector{"a VECTOR", vector_types};
constexpr TypeSet loop{"a loop (EDGE_LOOP, VERTEX_LOOP, POLY_LOOP)", loop_types};
constexpr TypeSet face_bound{"a FACE_BOUND or FACE_OUTER_BOUND", face_bound_types};
constexpr TypeSet curve{"a curve", curve_types};
constexpr TypeSet any_entity{"an entity", {}};

/// How deep the references sit in the parameter.
enum class Nesting { single, list, grid };

/// A parameter that OCCT 7.6's translators dereference without a null check: OCCT's reader makes
/// it null when the reference is dangling, `$`, `*` or of another type, and the read crashes
/// (SIGSEGV). Found by replacing, one at a time, every reference of every entity type of the
/// generated sample and of two corpus files by each of those four and reading the result.
struct RequiredReference {
  std::string_view record;
  std::size_t param;
  Nesting nesting;
  TypeSet types;
  bool optional = false;                    ///< `$` allowed (the schema's OPTIONAL), else refused
  /// The record of a complex instance, which holds only its own attributes; else a simple
  /// instance's, which holds the inherited ones too (the name first).
  bool in_complex = false;
};

constexpr RequiredReference required_references[] = {
    {"B_SPLINE_CURVE_WITH_KNOTS", 2, Nesting::list, cartesian_point},
    {"BEZIER_CURVE", 2, Nesting::list, cartesian_point},
    {"UNIFORM_CURVE", 2, Nesting::list, cartesian_point},
    {"QUASI_UNIFORM_CURVE", 2, Nesting::list, cartesian_point},
    {"B_SPLINE_CURVE", 1, Nesting::list, cartesian_point, false, true},
    {"B_SPLINE_SURFACE_WITH_KNOTS", 3, Nesting::grid, cartesian_point},
    {"BEZIER_SURFACE", 3, Nesting::grid, cartesian_point},
    {"UNIFORM_SURFACE", 3, Nesting::grid, cartesian_point},
    {"QUASI_UNIFORM_SURFACE", 3, Nesting::grid, cartesian_point},
    {"B_SPLINE_SURFACE", 2, Nesting::grid, cartesian_point, false, true},
    {"VERTEX_POINT", 1, Nesting::single, point},
    {"AXIS2_PLACEMENT_3D", 1, Nesting::single, cartesian_point},
    {"AXIS2_PLACEMENT_3D", 2, Nesting::single, direction, true},
    {"AXIS2_PLACEMENT_3D", 3, Nesting::single, direction, true},
    {"AXIS2_PLACEMENT_2D", 1, Nesting::single, cartesian_point},
    {"AXIS2_PLACEMENT_2D", 2, Nesting::single, direction, true},
    {"AXIS1_PLACEMENT", 1, Nesting::single, cartesian_point},
    {"AXIS1_PLACEMENT", 2, Nesting::single, direction, true},
    {"LINE", 1, Nesting::single, cartesian_point},
    {"LINE", 2, Nesting::single, vector},
    {"VECTOR", 1, Nesting::single, direction},
    {"FACE_BOUND", 1, Nesting::single, loop},
    {"FACE_OUTER_BOUND", 1, Nesting::single, loop},
    {"ADVANCED_FACE", 1, Nesting::list, face_bound},
    {"ADVANCED_FACE", 2, Nesting::single, any_entity},
    {"FACE_SURFACE", 1, Nesting::list, face_bound},
    {"FACE_SURFACE", 2, Nesting::single, any_entity},
    {"REPRESENTATION_RELATIONSHIP_WITH_TRANSFORMATION", 0, Nesting::single, any_entity, false, true},
    {"DEFINITIONAL_REPRESENTATION", 1, Nesting::list, curve},
};

/// Records whose reals are coordinates or lengths: an absurd magnitude there makes OCCT's
/// geometry and healing run for tens of seconds (1e300) or overflow.
constexpr std::array<std::string_view, 9> measured_records = {
    "CARTESIAN_POINT", "VECTOR", "CIRCLE", "ELLIPSE", "CYLINDRICAL_SURFACE", "CONICAL_SURFACE",
    "SPHERICAL_SURFACE", "TOROIDAL_SURFACE", "DEGENERATE_TOROIDAL_SURFACE"};

/// Management data (who, when, approved by whom), which OCCT's reader never follows for a
/// shape: real exporters leave dangling references there (koch's PERSON_AND_ORGANIZATION names
/// #18446744073709551615) and OCCT reads the file.
bool is_management_record(std::string_view name) {
  for (std::string_view word : {"PERSON", "ORGANIZATION", "APPROVAL", "DATE", "TIME", "SECURITY_CLASSIFICATION"})
    if (name.find(word) != std::string_view::npos) return true;
  return false;
}

bool is_management(const ParsedInstance& p) {
  return std::all_of(p.records.begin(), p.records.end(), [](const Record& r) { return is_management_record(r.name); });
}

template <class F>
void for_each_ref(const Param& p, F&& f) {
  if (p.kind == Kind::ref) f(p.ref);
  for (const Param& item : p.items) for_each_ref(item, f);
}

std::string describe(const Param& p) {
  switch (p.kind) {
    case Kind::omitted: return "$";
    case Kind::derived: return "*";
    case Kind::ref: return "#" + std::to_string(p.ref);
    default: return "no reference";
  }
}

bool has_type(const Part21File& file, const InstanceRecord& target, const TypeSet& set) {
  const auto& types = set.types;
  if (types.empty()) return true;
  if (!target.complex) return std::find(types.begin(), types.end(), file.type_name(target)) != types.end();
  auto parsed = parse_instance(file, target);
  if (!parsed) return false;
  for (const Record& r : parsed->records)
    if (std::find(types.begin(), types.end(), r.name) != types.end()) return true;
  return false;
}

Result<void> check_reference(const Part21File& file, std::uint64_t id, const RequiredReference& rule, const Param& p) {
  const std::string where = std::string(rule.record) + " parameter " + std::to_string(rule.param + 1);
  if (rule.optional && p.kind == Kind::omitted) return {};
  if (p.kind != Kind::ref) return refuse(id, where + " is " + describe(p) + ", not a reference to " + std::string(rule.types.name));
  const InstanceRecord* target = file.find(p.ref);
  if (!target) return refuse(id, where + " names #" + std::to_string(p.ref) + ", which is not in the file");
  if (!has_type(file, *target, rule.types))
    return refuse(id, where + " names #" + std::to_string(p.ref) + ", which is not " + std::string(rule.types.name));
  return {};
}

Result<void> check_required(const Part21File& file, std::uint64_t id, bool complex, const Record& record) {
  for (const RequiredReference& rule : required_references) {
    if (rule.record != record.name || rule.in_complex != complex) continue;
    const std::string where = std::string(rule.record) + " parameter " + std::to_string(rule.param + 1);
    if (rule.param >= record.params.size()) return refuse(id, std::string(rule.record) + " has too few parameters");
    const Param& p = record.params[rule.param];
    if (rule.nesting == Nesting::single) {
      if (auto ok = check_reference(file, id, rule, p); !ok) return ok;
      continue;
    }
    if (p.kind != Kind::list || p.items.empty()) return refuse(id, where + " is not a list of references");
    for (const Param& item : p.items) {
      if (rule.nesting == Nesting::list) {
        if (auto ok = check_reference(file, id, rule, item); !ok) return ok;
        continue;
      }
      if (item.kind != Kind::list || item.items.empty()) return refuse(id, where + " is not a list of lists of references");
      for (const Param& cell : item.items)
        if (auto ok = check_reference(file, id, rule, cell); !ok) return ok;
    }
  }
  return {};
}

std::string short_real(double x) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3g", x);
  return buf;
}

Result<void> check_magnitudes(std::uint64_t id, const Param& p, std::string_view record) {
  if ((p.kind == Kind::real || p.kind == Kind::integer) && !(std::abs(p.real) <= max_magnitude))
    return refuse(id, std::string(record) + " holds " + short_real(p.real) + ", beyond the largest magnitude accepted (" +
                          short_real(max_magnitude) + ")");
  for (const Param& item : p.items)
    if (auto ok = check_magnitudes(id, item, record); !ok) return ok;
  return {};
}

/// What OCCT's Geom_BSplineCurve / Geom_BSplineSurface constructors require, beyond
/// check_consistency: degree 1..25, multiplicities up to the degree (+ 1 at the ends), positive
/// weights.
/// Otherwise OCCT's reader drops the entity and the face on it vanishes without a word.
Result<void> check_bspline(const Part21File& file, const InstanceRecord& inst) {
  auto view = view_bspline(file, inst);
  if (!view) return fail(Errc::parse_error, view.error().message);
  const BsplineView& v = *view;
  const std::string where = "B-spline entity #" + std::to_string(v.id) + ": ";
  const auto directions = v.kind == BsplineKind::surface ? std::vector<const KnotVector*>{&v.u, &v.v}
                                                          : std::vector<const KnotVector*>{&v.u};
  for (const KnotVector* d : directions) {
    if (d->degree < 1 || d->degree > occt_max_degree)
      return fail(Errc::parse_error, where + "degree " + std::to_string(d->degree) + " outside 1.." + std::to_string(occt_max_degree));
    for (double k : d->knots)
      if (!(std::abs(k) <= max_magnitude))
        return fail(Errc::parse_error, where + "knot " + short_real(k) + " beyond the largest magnitude accepted (" +
                                           short_real(max_magnitude) + ")");
  }
  if (auto ok = check_consistency(v); !ok) return fail(Errc::parse_error, ok.error().message);
  for (const KnotVector* d : directions)
    for (std::size_t i = 0; i < d->mults.size(); ++i) {
      const bool end = i == 0 || i + 1 == d->mults.size();
      if (d->mults[i] > d->degree + (end ? 1 : 0))
        return fail(Errc::parse_error, where + (end ? "end" : "interior") + " multiplicity " + std::to_string(d->mults[i]) +
                                           " above the degree " + std::to_string(d->degree) + (end ? " + 1" : ""));
    }
  for (const auto& row : v.weights)
    for (double w : row)
      if (!(w > 0.0 && w <= max_magnitude))
        return fail(Errc::parse_error, where + "weight " + short_real(w) + " is not in (0, " + short_real(max_magnitude) + "]");
  return {};
}

/// Refuses a cycle of references (an entity that names itself, directly or through others):
/// OCCT's translators recurse along references and overflow the stack. Iterative, so that a long
/// chain cannot overflow ours. `targets[offsets[k]..offsets[k+1])` are the instances k names.
Result<void> check_acyclic(const Part21File& file, const std::vector<std::uint32_t>& offsets,
                           const std::vector<std::uint32_t>& targets) {
  const std::size_t n = file.instances().size();
  enum : std::uint8_t { unseen, open, done };
  std::vector<std::uint8_t> state(n, unseen);
  std::vector<std::pair<std::uint32_t, std::uint32_t>> stack;  // instance, next edge
  for (std::uint32_t root = 0; root < n; ++root) {
    if (state[root] != unseen) continue;
    state[root] = open;
    stack.push_back({root, offsets[root]});
    while (!stack.empty()) {
      auto& [k, edge] = stack.back();
      if (edge == offsets[k + 1]) {
        state[k] = done;
        stack.pop_back();
        continue;
      }
      const std::uint32_t next = targets[edge++];
      if (state[next] == open)
        return refuse(file.instances()[next].id, "refers to itself through #" + std::to_string(file.instances()[k].id) +
                                                     " (a cycle of references)");
      if (state[next] == unseen) {
        state[next] = open;
        stack.push_back({next, offsets[next]});
      }
    }
  }
  return {};
}

}  // namespace

Result<void> check_input(const Part21File& file, InputUse use) {
  const auto& instances = file.instances();
  std::vector<std::uint32_t> offsets;
  std::vector<std::uint32_t> targets;
  offsets.reserve(instances.size() + 1);
  targets.reserve(instances.size() * 3);
  const InstanceRecord* first = instances.empty() ? nullptr : &instances.front();
  for (const InstanceRecord& inst : instances) {
    offsets.push_back(static_cast<std::uint32_t>(targets.size()));
    auto parsed = parse_instance(file, inst);
    if (!parsed) return Unexpected(parsed.error());
    const bool management = is_management(*parsed);
    std::uint64_t dangling = 0;
    for (const Record& r : parsed->records) {
      for (const Param& p : r.params)
        for_each_ref(p, [&](std::uint64_t ref) {
          const InstanceRecord* target = file.find(ref);
          if (target) targets.push_back(static_cast<std::uint32_t>(target - first));
          else if (dangling == 0) dangling = ref;
        });
      if (auto ok = check_required(file, inst.id, parsed->complex, r); !ok) return ok;
      if (std::find(measured_records.begin(), measured_records.end(), r.name) != measured_records.end())
        for (const Param& p : r.params)
          if (auto ok = check_magnitudes(inst.id, p, r.name); !ok) return ok;
    }
    if (dangling != 0 && !management) return refuse(inst.id, "refers to #" + std::to_string(dangling) + ", which is not in the file");
    if (use == InputUse::cover && is_bspline_with_knots(file, inst))
      if (auto ok = check_bspline(file, inst); !ok) return ok;
  }
  offsets.push_back(static_cast<std::uint32_t>(targets.size()));
  return check_acyclic(file, offsets, targets);
}

Result<Part21File> scan_input(const std::filesystem::path& path, InputUse use) {
  auto bytes = read_bytes(path);
  if (!bytes) return Unexpected(std::move(bytes).error());
  auto file = scan(std::move(*bytes));
  if (!file) return fail(file.error().code, path.string() + ": " + file.error().message);
  if (auto ok = check_input(*file, use); !ok) return fail(ok.error().code, path.string() + ": " + ok.error().message);
  return file;
}

}  // namespace knotmark::step
