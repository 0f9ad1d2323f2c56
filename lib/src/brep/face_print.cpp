// Face prints and their matching (docs/brep.md, "Face prints"): what a face is, independently of
// its parameterization, of entity order and of the mark, so that verify can judge every face.
#include <BRepTools.hxx>
#include <BRep_Tool.hxx>
#include <Geom_BSplineSurface.hxx>
#include <Geom_BezierSurface.hxx>
#include <Geom_ConicalSurface.hxx>
#include <Geom_CylindricalSurface.hxx>
#include <Geom_OffsetSurface.hxx>
#include <Geom_Plane.hxx>
#include <Geom_SphericalSurface.hxx>
#include <Geom_SurfaceOfLinearExtrusion.hxx>
#include <Geom_SurfaceOfRevolution.hxx>
#include <Geom_ToroidalSurface.hxx>
#include <ShapeCustom_Surface.hxx>
#include <TopExp.hxx>
#include <TopTools_IndexedMapOfShape.hxx>
#include <TopoDS.hxx>
#include <TopoDS_Edge.hxx>
#include <TopoDS_Vertex.hxx>
#include <gp_Pnt.hxx>
#include <gp_Trsf.hxx>

#include <sodium.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <map>

#include "brep/face_print.h"
#include "brep/model.h"

namespace knotmark {

const char* to_string(SurfaceKind kind) noexcept {
  switch (kind) {
    case SurfaceKind::plane: return "plane";
    case SurfaceKind::cylinder: return "cylinder";
    case SurfaceKind::cone: return "cone";
    case SurfaceKind::sphere: return "sphere";
    case SurfaceKind::torus: return "torus";
    case SurfaceKind::bspline: return "bspline";
    case SurfaceKind::bezier: return "bezier";
    case SurfaceKind::revolution: return "revolution";
    case SurfaceKind::extrusion: return "extrusion";
    case SurfaceKind::offset: return "offset";
    case SurfaceKind::other: return "other";
  }
  return "other";
}

}  // namespace knotmark

namespace knotmark::brep {
namespace {

/// Lengths are quantized to this fraction of the model size, the control-net fingerprint's
/// quantum (docs/brep.md); unit directions and angles (radians) to the same fraction of 1.
constexpr double face_quantum_rel = 1e-9;
/// Prints within this fraction of the model size (lengths) or of 1 (directions, angles, normalised
/// knots, relative weights) are the same face: extraction's net matching tolerance, so that every
/// re-export whose mark still reads judges its faces the same.
constexpr double face_tolerance_rel = net_match_tolerance_rel;
constexpr auto face_tolerance_quanta = std::int64_t(face_tolerance_rel / face_quantum_rel);

using Ints = std::vector<std::int64_t>;

/// `t` as an OCCT transformation: rotation first, then scale about the origin, then the shift.
gp_Trsf trsf_of(const Similarity& t) {
  const auto& r = t.rotation;
  gp_Trsf rotation, scale, shift;
  rotation.SetValues(r[0][0], r[0][1], r[0][2], 0, r[1][0], r[1][1], r[1][2], 0, r[2][0], r[2][1], r[2][2], 0);
  scale.SetScale(gp_Pnt(0, 0, 0), t.scale);
  shift.SetTranslation(gp_Vec(t.shift[0], t.shift[1], t.shift[2]));
  return shift * scale * rotation;
}

/// FacePrint::parameter_values: the count of entries compared exactly (multiplicities, counts),
/// those entries, then the quantized reals compared within the tolerance.
Ints parameter_values(const Ints& exact, const Ints& reals) {
  Ints out{std::int64_t(exact.size())};
  out.insert(out.end(), exact.begin(), exact.end());
  out.insert(out.end(), reals.begin(), reals.end());
  return out;
}

struct Quantizer {
  double length_quantum = face_quantum_rel;
  std::int64_t length(double x) const { return std::llround(x / length_quantum); }
  static std::int64_t unit(double x) { return std::llround(x / face_quantum_rel); }
  void push_point(Ints& out, const gp_XYZ& p) const {
    out.insert(out.end(), {length(p.X()), length(p.Y()), length(p.Z())});
  }
  static void push_dir(Ints& out, const gp_XYZ& d) { out.insert(out.end(), {unit(d.X()), unit(d.Y()), unit(d.Z())}); }
};

/// An axis or normal as a line: the sign that makes its largest component positive (the exact
/// tie of a 45° direction is caught by the matcher, which also tries the negated direction).
gp_XYZ unsigned_direction(const gp_Dir& d) {
  const gp_XYZ v = d.XYZ();
  const double a[3] = {v.X(), v.Y(), v.Z()};
  int k = 0;
  for (int i = 1; i < 3; ++i)
    if (std::abs(a[i]) > std::abs(a[k])) k = i;
  return a[k] < 0 ? v.Reversed() : v;
}

std::uint64_t hash64(const Ints& values) {
  // BLAKE2b (libsodium, already a dependency), 8 bytes: only "did it change" is asked of it.
  std::uint64_t out = 0;
  crypto_generichash(reinterpret_cast<unsigned char*>(&out), sizeof out,
                     reinterpret_cast<const unsigned char*>(values.data()), values.size() * sizeof(std::int64_t),
                     nullptr, 0);
  return out;
}

/// Centroid and RMS spread of points, in an order-independent way (sorted before summing).
void push_moments(Ints& out, std::vector<gp_XYZ> points, const Quantizer& q) {
  std::sort(points.begin(), points.end(), [](const gp_XYZ& a, const gp_XYZ& b) {
    return std::array{a.X(), a.Y(), a.Z()} < std::array{b.X(), b.Y(), b.Z()};
  });
  gp_XYZ c(0, 0, 0);
  for (const gp_XYZ& p : points) c += p;
  if (!points.empty()) c /= double(points.size());
  double spread = 0;
  for (const gp_XYZ& p : points) spread += (p - c).SquareModulus();
  if (!points.empty()) spread = std::sqrt(spread / double(points.size()));
  q.push_point(out, c);
  out.push_back(q.length(spread));
}

void push_position(Ints& out, const gp_Ax3& a, const Quantizer& q) {
  q.push_point(out, a.Location().XYZ());
  Quantizer::push_dir(out, a.Direction().XYZ());
  Quantizer::push_dir(out, a.XDirection().XYZ());
  out.push_back(a.Direct() ? 1 : 0);
}

/// Knots mapped onto [0, 1] with multiplicities, read from the end that gives the smaller
/// sequence: invariant under affine changes and reversal (which fit_map treats as no change).
Ints normalised_knots(const KnotVector& k) {
  const Interval d = k.domain();
  Ints forward, backward;
  for (std::size_t i = 0; i < k.knots.size(); ++i) {
    forward.insert(forward.end(), {Quantizer::unit((k.knots[i] - d.lo) / d.length()), k.mults[i]});
    const std::size_t j = k.knots.size() - 1 - i;
    backward.insert(backward.end(), {Quantizer::unit((d.hi - k.knots[j]) / d.length()), k.mults[j]});
  }
  return std::min(forward, backward);
}

/// `stored` as stored (its net's fingerprint), `moved` the same surface in the frame being printed.
/// The rest of the print is taken from `moved` in its closed form (closed_form).
void describe_bspline(const Geom_BSplineSurface& stored, const Handle(Geom_BSplineSurface)& moved, const Quantizer& q,
                      double model_size, FacePrint& out) {
  out.kind = SurfaceKind::bspline;
  out.net = print_surface(stored, model_size).fingerprint;
  const Handle(Geom_BSplineSurface) periodic = closed_form(*moved, face_tolerance_rel * model_size);
  const Geom_BSplineSurface& s = periodic.IsNull() ? *moved : *periodic;
  const RepeatedRows rep = repeated_rows(s);
  const PoleCounts counts = distinct_pole_counts(s);
  const int nu = int(counts.u), nv = int(counts.v);
  // Named pairs: std::minmax returns references, which must not outlive temporaries.
  const std::pair<int, int> du{s.UDegree(), nu}, dv{s.VDegree(), nv};
  const auto& [a, b] = std::minmax(du, dv);
  out.surface = {a.first, a.second, b.first, b.second};
  std::vector<gp_XYZ> poles;
  for (int i = 1; i <= nu; ++i)
    for (int j = 1; j <= nv; ++j) poles.push_back(s.Pole(i, j).XYZ());
  push_moments(out.surface, std::move(poles), q);
  // The parameterization: both directions' normalised knots (in sorted order: a u/v swap is no
  // change of the point set either) and the sorted weights relative to the largest.
  Ints ku = normalised_knots(u_knots(s)), kv = normalised_knots(v_knots(s));
  if (kv < ku) std::swap(ku, kv);
  Ints params = ku;
  params.push_back(-1);
  params.insert(params.end(), kv.begin(), kv.end());
  const WeightGrid w = without_repeated(weights_of(s), rep);
  const double top = w.w.empty() ? 1.0 : *std::max_element(w.w.begin(), w.w.end());
  Ints weights;
  for (double x : w.w) weights.push_back(Quantizer::unit(x / top));
  std::sort(weights.begin(), weights.end());
  params.push_back(-1);
  params.insert(params.end(), weights.begin(), weights.end());
  out.parameters = hash64(params);
  // The same data for a tolerant comparison: multiplicities exact, knot values and (only when
  // they differ: a non-rational net has all 1) weights within the tolerance.
  Ints exact, reals;
  for (const Ints* k : {&ku, &kv}) {
    for (std::size_t i = 0; i + 1 < k->size(); i += 2) {
      reals.push_back((*k)[i]);
      exact.push_back((*k)[i + 1]);
    }
    exact.push_back(-1);
  }
  exact.push_back(std::int64_t(weights.size()));
  if (!weights.empty() && weights.front() != weights.back()) reals.insert(reals.end(), weights.begin(), weights.end());
  out.parameter_values = parameter_values(exact, reals);
}

void describe_bezier(const Geom_BezierSurface& s, const Quantizer& q, FacePrint& out) {
  out.kind = SurfaceKind::bezier;
  const std::pair<int, int> du{s.UDegree(), s.NbUPoles()}, dv{s.VDegree(), s.NbVPoles()};
  const auto& [a, b] = std::minmax(du, dv);
  out.surface = {a.first, a.second, b.first, b.second};
  std::vector<gp_XYZ> poles;
  Ints weights;
  for (int i = 1; i <= s.NbUPoles(); ++i)
    for (int j = 1; j <= s.NbVPoles(); ++j) {
      poles.push_back(s.Pole(i, j).XYZ());
      weights.push_back(Quantizer::unit(s.Weight(i, j)));
    }
  push_moments(out.surface, std::move(poles), q);
  std::sort(weights.begin(), weights.end());
  out.parameters = hash64(weights);
  out.parameter_values = parameter_values({std::int64_t(weights.size())}, weights);
}

/// Surfaces without canonical data here (revolution, extrusion, offset, other): points of the
/// surface over the face's parameter box. The mark never touches these surfaces.
/// `s` is in the printed frame, moved by `motion` from the face's own surface (whose parameter
/// box the face's pcurves give).
void describe_sampled(const Handle(Geom_Surface)& s, const TopoDS_Face& face, const std::optional<gp_Trsf>& motion,
                      const Quantizer& q, FacePrint& out) {
  double u0 = 0, u1 = 1, v0 = 0, v1 = 1;
  BRepTools::UVBounds(face, u0, u1, v0, v1);
  const double huge = 1e100;  // an unbounded face (no wire): sample a unit box instead
  if (!(std::abs(u0) < huge && std::abs(u1) < huge && std::abs(v0) < huge && std::abs(v1) < huge)) {
    u0 = v0 = 0;
    u1 = v1 = 1;
  }
  if (motion) {  // a scale may rescale parameters (an extrusion's length along its direction)
    s->TransformParameters(u0, v0, *motion);
    s->TransformParameters(u1, v1, *motion);
  }
  std::vector<gp_XYZ> points;
  Ints ordered;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) {
      const gp_XYZ p = s->Value(u0 + (u1 - u0) * i / 2, v0 + (v1 - v0) * j / 2).XYZ();
      points.push_back(p);
      q.push_point(ordered, p);
    }
  push_moments(out.surface, std::move(points), q);
  out.parameters = hash64(ordered);
}

void describe_surface(const TopoDS_Face& face, const Quantizer& q, double model_size,
                      const std::optional<gp_Trsf>& motion, FacePrint& out) {
  TopLoc_Location loc;
  const Handle(Geom_Surface) stored = BRep_Tool::Surface(face, loc);
  if (stored.IsNull()) return;  // kind other, no surface data
  const Handle(Geom_Surface) raw = unwrap(stored);
  auto moved = [&](const Handle(Geom_Surface)& g) {
    return motion ? Handle(Geom_Surface)::DownCast(g->Transformed(*motion)) : g;
  };
  // B-spline nets are taken untransformed, as their fingerprints are (all_nets); the rest in the
  // face's frame.
  if (auto b = Handle(Geom_BSplineSurface)::DownCast(raw))
    return describe_bspline(*b, Handle(Geom_BSplineSurface)::DownCast(moved(b)), q, model_size, out);
  const Handle(Geom_Surface) s =
      moved(loc.IsIdentity() ? raw : Handle(Geom_Surface)::DownCast(raw->Transformed(loc.Transformation())));
  Ints params;
  if (auto p = Handle(Geom_Plane)::DownCast(s)) {
    out.kind = SurfaceKind::plane;
    const gp_XYZ n = unsigned_direction(p->Position().Direction());
    Quantizer::push_dir(out.surface, n);
    out.surface.push_back(q.length(n.Dot(p->Location().XYZ())));
    push_position(params, p->Position(), q);
  } else if (auto c = Handle(Geom_CylindricalSurface)::DownCast(s)) {
    out.kind = SurfaceKind::cylinder;
    const gp_XYZ a = unsigned_direction(c->Position().Direction()), o = c->Location().XYZ();
    Quantizer::push_dir(out.surface, a);
    q.push_point(out.surface, o - a * a.Dot(o));
    out.surface.push_back(q.length(c->Radius()));
    push_position(params, c->Position(), q);
    params.push_back(q.length(c->Radius()));
  } else if (auto k = Handle(Geom_ConicalSurface)::DownCast(s)) {
    out.kind = SurfaceKind::cone;
    gp_XYZ axis = k->Position().Direction().XYZ();
    double angle = k->SemiAngle();
    if (angle < 0) {  // the axis that points where the cone opens
      axis.Reverse();
      angle = -angle;
    }
    q.push_point(out.surface, k->Apex().XYZ());
    Quantizer::push_dir(out.surface, axis);
    out.surface.push_back(Quantizer::unit(angle));
    push_position(params, k->Position(), q);
    params.insert(params.end(), {q.length(k->RefRadius()), Quantizer::unit(k->SemiAngle())});
  } else if (auto e = Handle(Geom_SphericalSurface)::DownCast(s)) {
    out.kind = SurfaceKind::sphere;
    q.push_point(out.surface, e->Location().XYZ());
    out.surface.push_back(q.length(e->Radius()));
    push_position(params, e->Position(), q);
    params.push_back(q.length(e->Radius()));
  } else if (auto t = Handle(Geom_ToroidalSurface)::DownCast(s)) {
    out.kind = SurfaceKind::torus;
    q.push_point(out.surface, t->Location().XYZ());
    Quantizer::push_dir(out.surface, unsigned_direction(t->Position().Direction()));
    out.surface.insert(out.surface.end(), {q.length(t->MajorRadius()), q.length(t->MinorRadius())});
    push_position(params, t->Position(), q);
    params.insert(params.end(), {q.length(t->MajorRadius()), q.length(t->MinorRadius())});
  } else if (auto z = Handle(Geom_BezierSurface)::DownCast(s)) {
    return describe_bezier(*z, q, out);
  } else {
    out.kind = s->IsKind(STANDARD_TYPE(Geom_SurfaceOfRevolution))        ? SurfaceKind::revolution
               : s->IsKind(STANDARD_TYPE(Geom_SurfaceOfLinearExtrusion)) ? SurfaceKind::extrusion
               : s->IsKind(STANDARD_TYPE(Geom_OffsetSurface))            ? SurfaceKind::offset
                                                                         : SurfaceKind::other;
    return describe_sampled(s, face, motion, q, out);
  }
  out.parameters = hash64(params);
}

void describe_boundary(const TopoDS_Face& face, const Quantizer& q, const std::optional<gp_Trsf>& motion,
                       FacePrint& out) {
  TopTools_IndexedMapOfShape edges, vertices;
  TopExp::MapShapes(face, TopAbs_EDGE, edges);
  TopExp::MapShapes(face, TopAbs_VERTEX, vertices);
  // Degenerate edges (at a pole) are left out: shape healing on re-read may add them.
  for (int i = 1; i <= edges.Extent(); ++i) out.edges += !BRep_Tool::Degenerated(TopoDS::Edge(edges(i)));
  std::vector<gp_XYZ> points;
  for (int i = 1; i <= vertices.Extent(); ++i) {
    gp_Pnt p = BRep_Tool::Pnt(TopoDS::Vertex(vertices(i)));
    if (motion) p.Transform(*motion);
    points.push_back(p.XYZ());
  }
  out.vertices = std::uint32_t(points.size());
  Ints moments;
  push_moments(moments, std::move(points), q);
  std::copy(moments.begin(), moments.end(), out.vertex_moments.begin());
}

// --- matching -----------------------------------------------------------------------------------

bool within(std::int64_t a, std::int64_t b) { return std::llabs(a - b) <= face_tolerance_quanta; }

/// Leading entries of FacePrint::surface that are counts (degrees, pole numbers): compared exactly.
std::size_t count_entries(SurfaceKind k) { return k == SurfaceKind::bspline || k == SurfaceKind::bezier ? 4 : 0; }

/// Entries of FacePrint::surface that change sign with an unsigned direction (see unsigned_direction).
std::vector<std::size_t> signed_entries(SurfaceKind k) {
  switch (k) {
    case SurfaceKind::plane: return {0, 1, 2, 3};  // the normal and the offset along it
    case SurfaceKind::cylinder: return {0, 1, 2};
    case SurfaceKind::torus: return {3, 4, 5};
    default: return {};
  }
}

bool surfaces_near(const FacePrint& a, const FacePrint& b) {
  if (a.kind != b.kind || a.surface.size() != b.surface.size()) return false;
  if (a.kind == SurfaceKind::bspline && a.net == b.net) return true;
  const std::size_t counts = count_entries(a.kind);
  for (std::size_t k = 0; k < counts; ++k)
    if (a.surface[k] != b.surface[k]) return false;
  const std::vector<std::size_t> signed_at = signed_entries(a.kind);
  auto close = [&](bool negate) {
    for (std::size_t k = counts; k < a.surface.size(); ++k) {
      const bool flip = negate && std::find(signed_at.begin(), signed_at.end(), k) != signed_at.end();
      if (!within(a.surface[k], flip ? -b.surface[k] : b.surface[k])) return false;
    }
    return true;
  };
  return close(false) || (!signed_at.empty() && close(true));
}

bool same_counts(const FacePrint& a, const FacePrint& b) { return a.edges == b.edges && a.vertices == b.vertices; }

bool boundaries_near(const FacePrint& a, const FacePrint& b) {
  if (!same_counts(a, b)) return false;
  for (std::size_t k = 0; k < a.vertex_moments.size(); ++k)
    if (!within(a.vertex_moments[k], b.vertex_moments[k])) return false;
  return true;
}

double centroid_distance(const FacePrint& a, const FacePrint& b) {
  const auto& x = a.vertex_moments;
  const auto& y = b.vertex_moments;
  return std::hypot(double(x[0] - y[0]), double(x[1] - y[1]), double(x[2] - y[2]));
}

/// The boundaries cover the same region: centroids closer than the larger spread.
bool overlapping(const FacePrint& a, const FacePrint& b) {
  const double reach = double(std::max(a.vertex_moments[3], b.vertex_moments[3]) + face_tolerance_quanta);
  return centroid_distance(a, b) <= reach;
}

Ints exact_key(const FacePrint& p) {
  Ints key{std::int64_t(p.kind), p.edges, p.vertices};
  key.insert(key.end(), p.vertex_moments.begin(), p.vertex_moments.end());
  key.push_back(std::int64_t(p.surface.size()));
  key.insert(key.end(), p.surface.begin(), p.surface.end());
  for (std::size_t i = 0; i < p.net.size(); i += 8) {
    std::int64_t word = 0;
    for (std::size_t j = 0; j < 8; ++j) word = (word << 8) | p.net[i + j];
    key.push_back(word);
  }
  return key;
}

}  // namespace

Handle(Geom_BSplineSurface) closed_form(const Geom_BSplineSurface& s, double tolerance) {
  if (s.IsUPeriodic() && s.IsVPeriodic()) return nullptr;
  // ConvertToPeriodic changes the surface it is given even without `substitute`: work on a copy.
  const Handle(Geom_BSplineSurface) copy = Handle(Geom_BSplineSurface)::DownCast(s.Copy());
  ShapeCustom_Surface convert(copy);
  const Handle(Geom_BSplineSurface) out = Handle(Geom_BSplineSurface)::DownCast(convert.ConvertToPeriodic(false, tolerance));
  if (out.IsNull() || (out->IsUPeriodic() == s.IsUPeriodic() && out->IsVPeriodic() == s.IsVPeriodic())) return nullptr;
  return out;
}

std::vector<PrintedFace> print_faces(const TopoDS_Shape& shape, double model_size,
                                     const std::optional<Similarity>& to_cover) {
  const Quantizer q{(model_size > 0 ? model_size : 1.0) * face_quantum_rel};
  const std::optional<gp_Trsf> motion = to_cover ? std::optional<gp_Trsf>(trsf_of(*to_cover)) : std::nullopt;
  TopTools_IndexedMapOfShape located;
  TopExp::MapShapes(shape, TopAbs_FACE, located);
  std::vector<PrintedFace> out;
  std::map<const TopoDS_TShape*, std::size_t> index_of;
  for (int i = 1; i <= located.Extent(); ++i) {
    const TopoDS_Face face = TopoDS::Face(located(i).Located(TopLoc_Location()));
    auto [it, fresh] = index_of.emplace(face.TShape().get(), out.size());
    if (!fresh) {
      ++out[it->second].print.instances;  // another assembly instance of the same part face
      continue;
    }
    PrintedFace f{face, {}};
    describe_surface(face, q, model_size, motion, f.print);
    describe_boundary(face, q, motion, f.print);
    out.push_back(std::move(f));
  }
  return out;
}

std::vector<PrintedFace> print_face_instances(
    const TopoDS_Shape& shape, double model_size,
    const std::function<std::optional<Similarity>(const FacePlacement&)>& to_part) {
  const Quantizer q{(model_size > 0 ? model_size : 1.0) * face_quantum_rel};
  TopTools_IndexedMapOfShape located;
  TopExp::MapShapes(shape, TopAbs_FACE, located);
  std::vector<PrintedFace> out;
  // (face TShape, motion) -> its print in `out`: the instances of an unmoved assembly share one.
  std::map<std::pair<const TopoDS_TShape*, std::array<double, 13>>, std::size_t> printed;
  for (int i = 1; i <= located.Extent(); ++i) {
    const gp_Trsf at = located(i).Location().Transformation();
    FacePlacement m{};
    for (int r = 1; r <= 3; ++r)
      for (int c = 1; c <= 4; ++c) m[std::size_t((r - 1) * 4 + c - 1)] = at.Value(r, c);
    const std::optional<Similarity> t = to_part(m);
    std::array<double, 13> key{};
    if (t) {
      key[0] = t->scale;
      for (std::size_t r = 0; r < 3; ++r) {
        for (std::size_t c = 0; c < 3; ++c) key[1 + 3 * r + c] = t->rotation[r][c];
        key[10 + r] = t->shift[r];
      }
    }
    const TopoDS_Face face = TopoDS::Face(located(i).Located(TopLoc_Location()));
    auto [it, fresh] = printed.emplace(std::pair{face.TShape().get(), key}, out.size());
    if (!fresh) {
      out.push_back(out[it->second]);
      continue;
    }
    const std::optional<gp_Trsf> motion = t ? std::optional<gp_Trsf>(trsf_of(*t)) : std::nullopt;
    PrintedFace f{face, {}};
    describe_surface(face, q, model_size, motion, f.print);
    describe_boundary(face, q, motion, f.print);
    out.push_back(std::move(f));
  }
  return out;
}

bool same_parameters(const FacePrint& cover, const FacePrint& suspect) {
  if (cover.parameters == suspect.parameters) return true;
  const Ints& a = cover.parameter_values;
  const Ints& b = suspect.parameter_values;
  if (a.empty() || a.size() != b.size() || a[0] != b[0]) return false;
  const std::size_t exact = 1 + std::size_t(a[0]);
  for (std::size_t k = 0; k < a.size(); ++k)
    if (k < exact ? a[k] != b[k] : !within(a[k], b[k])) return false;
  return true;
}

std::vector<FacePair> match_faces(std::span<const FacePrint> cover, std::span<const FacePrint> suspect) {
  std::vector<FacePair> out(cover.size());
  std::vector<bool> used(suspect.size(), false);
  for (std::size_t i = 0; i < cover.size(); ++i) out[i].cover = i;

  // 1. Equal prints (a marked copy, a re-read, renumbered or reordered entities).
  std::map<Ints, std::vector<std::size_t>> by_key;
  for (std::size_t j = suspect.size(); j-- > 0;) by_key[exact_key(suspect[j])].push_back(j);
  for (std::size_t i = 0; i < cover.size(); ++i) {
    auto it = by_key.find(exact_key(cover[i]));
    if (it == by_key.end() || it->second.empty()) continue;
    const std::size_t j = it->second.back();
    it->second.pop_back();
    used[j] = true;
    out[i].suspect = j;
    out[i].same = true;
  }

  // 2..4: the rest, nearest candidate first among the unused suspect faces that pass `accept`.
  auto pair_rest = [&](auto accept, auto why) {
    for (std::size_t i = 0; i < cover.size(); ++i) {
      if (out[i].suspect) continue;
      std::optional<std::size_t> best;
      double best_d = std::numeric_limits<double>::infinity();
      for (std::size_t j = 0; j < suspect.size(); ++j) {
        if (used[j] || !accept(cover[i], suspect[j])) continue;
        const double d = centroid_distance(cover[i], suspect[j]);
        if (d < best_d) { best_d = d; best = j; }
      }
      if (!best) continue;
      used[*best] = true;
      out[i].suspect = best;
      out[i].why = why(cover[i], suspect[*best]);
      out[i].same = out[i].why.empty();
    }
  };
  // 2. Equal within re-export rounding.
  pair_rest([](const FacePrint& a, const FacePrint& b) { return surfaces_near(a, b) && boundaries_near(a, b); },
            [](const FacePrint&, const FacePrint&) { return std::string(); });
  // 3. The same boundary on another surface (a moved plane whose vertices stayed, another kind).
  pair_rest([](const FacePrint& a, const FacePrint& b) { return boundaries_near(a, b); },
            [](const FacePrint& a, const FacePrint& b) {
              return a.kind == b.kind ? std::string("surface differs")
                                      : std::string("surface ") + to_string(a.kind) + " became " + to_string(b.kind);
            });
  // 4. The same surface with another boundary over the same region (trimmed, extended, a hole).
  pair_rest([](const FacePrint& a, const FacePrint& b) { return surfaces_near(a, b) && overlapping(a, b); },
            [](const FacePrint&, const FacePrint&) { return std::string("boundary differs"); });

  for (std::size_t j = 0; j < suspect.size(); ++j)
    if (!used[j]) out.push_back({std::nullopt, j, false, "not in the cover"});
  return out;
}

}  // namespace knotmark::brep
