// The check's paired quadrature (quadrature.h). Derivation:
//
// The area of a face is ∫∫_D |S_u × S_v| du dv over its parametric domain D, its volume relative
// to O (1/3)∫∫_D (S − O)·(S_u × S_v) du dv (the divergence theorem, face by face). With
// F(u, v) = ∫_{v_b}^{v} f(u, w) dw, Green's theorem turns ∫∫_D f du dv into −∮_∂D F du over the
// face's wires (OCCT orients them with the material on the left of a forward face), which is how
// BRepGProp_Gauss integrates a trimmed face as well; here both the outer integral (along every
// pcurve, split at its knots) and the inner one (in v from a base line v_b to v(t), split at the
// surface's v-knots) are one fixed Gauss–Legendre rule.
//
// The marked copy's surface is S'(u(x), v(y)) = S(x, y), and its domain is the image of D (the
// boundary figure of the check proves the stego's own pcurves are the same paths). Substituting,
// ∫∫_{D'} f'(u', v') du' dv' = ∫∫_D f'(u(x), v(y)) u'(x) v'(y) dx dy: the stego's integral is the
// same rule at the same nodes with its integrand at the mapped nodes times the chain-rule factor.
// Node by node the two integrands are the same number up to rounding, so a faithful mark agrees
// to ~1e-15 whatever the rule's own error, and a changed surface shows at once.
#include "brep/quadrature.h"

#include <BRepAdaptor_Surface.hxx>
#include <BRep_Tool.hxx>
#include <Geom2d_BSplineCurve.hxx>
#include <Geom2d_Curve.hxx>
#include <Geom2d_Line.hxx>
#include <GeomAbs_SurfaceType.hxx>
#include <Geom_BSplineSurface.hxx>
#include <Precision.hxx>
#include <TopExp_Explorer.hxx>
#include <TopoDS.hxx>
#include <TopoDS_Edge.hxx>

#include <boost/math/quadrature/gauss.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <span>
#include <utility>
#include <vector>

#include "brep/model.h"

namespace knotmark::brep {
namespace {

/// A Gauss–Legendre rule on [−1, 1]: Boost.Math stores the non-negative half of the nodes.
struct Rule {
  std::vector<double> x, w;
};

template <unsigned N>
Rule make_rule() {
  using G = boost::math::quadrature::gauss<double, N>;
  Rule r;
  const auto& a = G::abscissa();
  const auto& w = G::weights();
  for (std::size_t i = a.size(); i-- > 0;) {
    if (a[i] == 0.0) continue;
    r.x.push_back(-a[i]);
    r.w.push_back(w[i]);
  }
  for (std::size_t i = 0; i < a.size(); ++i) {
    r.x.push_back(a[i]);
    r.w.push_back(w[i]);
  }
  return r;
}

const Rule* rule_of(int order) {
  static const Rule r4 = make_rule<4>(), r6 = make_rule<6>(), r8 = make_rule<8>(), r10 = make_rule<10>(),
                    r12 = make_rule<12>(), r16 = make_rule<16>(), r20 = make_rule<20>();
  switch (order) {
    case 4: return &r4;
    case 6: return &r6;
    case 8: return &r8;
    case 10: return &r10;
    case 12: return &r12;
    case 16: return &r16;
    case 20: return &r20;
    default: return nullptr;
  }
}

/// Angular directions of elementary surfaces are split every π/4 (as a B-spline's knots would be):
/// one 8-point rule over a whole turn of cos/sin would be ~1e-5 off.
constexpr double angular_step = std::numbers::pi / 4;

/// The parameters where the integrand of one surface direction loses smoothness (B-spline knots,
/// periodically extended) or, for angular directions, a grid fine enough for one rule per piece;
/// empty for a direction along which the integrand is smooth (lines of planes, cylinders, cones).
class Breaks {
 public:
  Breaks() = default;
  Breaks(std::vector<double> knots, double period) : knots_(std::move(knots)), period_(period) {}
  static Breaks angular() { return Breaks({0.0}, angular_step); }

  /// The ends of the pieces of [lo, hi]: lo, the breaks inside, hi.
  void pieces(double lo, double hi, std::vector<double>& out) const {
    inside(lo, hi, out);
    out.insert(out.begin(), lo);
    out.push_back(hi);
  }

  /// The breaks strictly inside (lo, hi), in increasing order, lo < hi.
  void inside(double lo, double hi, std::vector<double>& out) const {
    out.clear();
    if (knots_.empty()) return;
    if (period_ > 0) {
      const double first = knots_.front();
      const double shift_lo = std::floor((lo - first) / period_) * period_;
      for (double s = shift_lo; first + s < hi; s += period_)
        for (double k : knots_)
          if (k + s > lo && k + s < hi) out.push_back(k + s);
      std::sort(out.begin(), out.end());
      out.erase(std::unique(out.begin(), out.end()), out.end());
    } else {
      for (double k : knots_)
        if (k > lo && k < hi) out.push_back(k);
    }
  }

 private:
  std::vector<double> knots_;  ///< within one period when period_ > 0
  double period_ = 0;
};

struct SurfaceBreaks {
  Breaks u, v;
};

/// nullopt for a surface the rule does not take (offset, other): its parameterization may depend
/// on geometry that the mark changes.
std::optional<SurfaceBreaks> breaks_of(const BRepAdaptor_Surface& s) {
  SurfaceBreaks b;
  switch (s.GetType()) {
    case GeomAbs_Plane:
    case GeomAbs_BezierSurface:
    case GeomAbs_SurfaceOfExtrusion:
      return b;
    case GeomAbs_Cylinder:
    case GeomAbs_Cone:
    case GeomAbs_SurfaceOfRevolution:
      b.u = Breaks::angular();
      return b;
    case GeomAbs_Sphere:
    case GeomAbs_Torus:
      b.u = Breaks::angular();
      b.v = Breaks::angular();
      return b;
    case GeomAbs_BSplineSurface: {
      const Handle(Geom_BSplineSurface) bs = s.BSpline();
      std::vector<double> u(std::size_t(bs->NbUKnots())), v(std::size_t(bs->NbVKnots()));
      for (int i = 1; i <= bs->NbUKnots(); ++i) u[std::size_t(i - 1)] = bs->UKnot(i);
      for (int i = 1; i <= bs->NbVKnots(); ++i) v[std::size_t(i - 1)] = bs->VKnot(i);
      b.u = Breaks(std::move(u), bs->IsUPeriodic() ? bs->UPeriod() : 0.0);
      b.v = Breaks(std::move(v), bs->IsVPeriodic() ? bs->VPeriod() : 0.0);
      return b;
    }
    default:
      return std::nullopt;
  }
}

/// A stego B-spline surface whose knots are not the maps' images of the cover's: the maps do not
/// describe this pair, so the rule would compare different things (the caller integrates adaptively).
/// Relative to the knot range: far above the rounding of a mapped knot (~1e-16), far below a mark.
constexpr double knot_image_tolerance_rel = 1e-12;

bool maps_describe(const BRepAdaptor_Surface& cover, const BRepAdaptor_Surface& stego, const SurfaceMaps& maps) {
  if (cover.GetType() != stego.GetType()) return false;
  if (cover.GetType() != GeomAbs_BSplineSurface) return true;
  const Handle(Geom_BSplineSurface) a = cover.BSpline(), b = stego.BSpline();
  auto same = [](int n, auto knot_a, auto knot_b, const MobiusMap& g) {
    const double range = std::abs(knot_a(n) - knot_a(1));
    for (int i = 1; i <= n; ++i)
      if (!(std::abs(knot_b(i) - g(knot_a(i))) <= knot_image_tolerance_rel * std::max(range, 1e-300))) return false;
    return true;
  };
  return a->NbUKnots() == b->NbUKnots() && a->NbVKnots() == b->NbVKnots() &&
         same(a->NbUKnots(), [&](int i) { return a->UKnot(i); }, [&](int i) { return b->UKnot(i); }, maps.u) &&
         same(a->NbVKnots(), [&](int i) { return a->VKnot(i); }, [&](int i) { return b->VKnot(i); }, maps.v);
}

/// One node of the outer (boundary) integral: where it lies, and its weight times du/dt.
struct OuterNode {
  double u, v, w_du;
};

/// Pieces of a pcurve range [a, b]: at the pcurve's own knots, and for a line (the usual iso-line
/// boundary) also where it crosses a surface knot, so that each piece lies in one knot span.
void pcurve_breaks(const Handle(Geom2d_Curve)& pc, double a, double b, const SurfaceBreaks& sb,
                   std::vector<double>& out) {
  out = {a};
  const Handle(Geom2d_Curve) basis = unwrap(pc);
  std::vector<double> scratch;
  if (auto bs = Handle(Geom2d_BSplineCurve)::DownCast(basis)) {
    std::vector<double> knots(std::size_t(bs->NbKnots()));
    for (int i = 1; i <= bs->NbKnots(); ++i) knots[std::size_t(i - 1)] = bs->Knot(i);
    Breaks(std::move(knots), bs->IsPeriodic() ? bs->Period() : 0.0).inside(a, b, scratch);
    out.insert(out.end(), scratch.begin(), scratch.end());
  } else if (auto line = Handle(Geom2d_Line)::DownCast(basis)) {
    const gp_Pnt2d p = line->Value(0.0);
    const gp_Dir2d d = line->Direction();
    auto crossings = [&](const Breaks& br, double p0, double d0) {
      if (std::abs(d0) < 1e-300) return;
      double x0 = p0 + d0 * a, x1 = p0 + d0 * b;
      if (x0 > x1) std::swap(x0, x1);
      br.inside(x0, x1, scratch);
      for (double k : scratch) out.push_back((k - p0) / d0);
    };
    crossings(sb.u, p.X(), d.X());
    crossings(sb.v, p.Y(), d.Y());
  } else {
    // A conic or another pcurve: a few equal pieces (elementary pcurves on elementary surfaces).
    constexpr int pieces = 4;
    for (int i = 1; i < pieces; ++i) out.push_back(a + (b - a) * double(i) / pieces);
  }
  out.push_back(b);
  std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end()), out.end());
}

/// Where the rule may evaluate the surface: its parameter box, except in a periodic direction.
/// A pcurve that runs past a bound (within its edge's tolerance) is clamped to it (the path, so
/// its u stands still there), as BRepGProp_Gauss clamps to the face's UV box: past its bounds a B-spline is the polynomial
/// continuation of its end span, which explodes on a short one (occt__trj7_b1-ec-214 face 311: a
/// last u span of 3.7e-7, a pcurve 9e-4 past it, |S_u × S_v| of 1e17 there). Both sides are
/// clamped in the cover's parameters; the maps fix the bounds, so the stego is still evaluated
/// at the image of the same point.
struct ParameterBox {
  double u0, u1, v0, v1;
  static ParameterBox of(const BRepAdaptor_Surface& s) {
    constexpr double inf = std::numeric_limits<double>::infinity();
    const bool pu = s.IsUPeriodic(), pv = s.IsVPeriodic();
    return {pu ? -inf : s.FirstUParameter(), pu ? inf : s.LastUParameter(), pv ? -inf : s.FirstVParameter(),
            pv ? inf : s.LastVParameter()};
  }
};

/// The outer nodes of a face's boundary; false when an edge has no pcurve.
bool boundary_nodes(const TopoDS_Face& forward, const SurfaceBreaks& sb, const ParameterBox& box, const Rule& rule,
                    std::vector<OuterNode>& out) {
  std::vector<double> cuts;
  for (TopExp_Explorer x(forward, TopAbs_EDGE); x.More(); x.Next()) {
    const TopoDS_Edge& e = TopoDS::Edge(x.Current());
    const TopAbs_Orientation o = e.Orientation();
    // Internal and external edges bound nothing (BRepGProp_Domain skips them too).
    if (o != TopAbs_FORWARD && o != TopAbs_REVERSED) continue;
    double a = 0, b = 0;
    const Handle(Geom2d_Curve) pc = BRep_Tool::CurveOnSurface(e, forward, a, b);
    if (pc.IsNull()) return false;
    const double sign = o == TopAbs_REVERSED ? -1.0 : 1.0;  // traversed from b to a
    pcurve_breaks(pc, a, b, sb, cuts);
    for (std::size_t s = 0; s + 1 < cuts.size(); ++s) {
      const double mid = 0.5 * (cuts[s] + cuts[s + 1]), half = 0.5 * (cuts[s + 1] - cuts[s]);
      for (std::size_t k = 0; k < rule.x.size(); ++k) {
        gp_Pnt2d p;
        gp_Vec2d d;
        pc->D1(mid + half * rule.x[k], p, d);
        // On the clamped path u stands still where the pcurve is past a u bound.
        const double u = std::clamp(p.X(), box.u0, box.u1);
        out.push_back({u, std::clamp(p.Y(), box.v0, box.v1), u == p.X() ? sign * half * rule.w[k] * d.X() : 0.0});
      }
    }
  }
  return true;
}

/// The integrands at one surface point: |n| and (P − O)·n / 3, n = S_u × S_v scaled by `jacobian`.
struct Density {
  double area, volume;
};
inline Density density(const BRepAdaptor_Surface& s, double u, double v, double jacobian, const gp_Pnt& origin) {
  gp_Pnt p;
  gp_Vec su, sv;
  s.D1(u, v, p, su, sv);
  const gp_Vec n = su.Crossed(sv) * jacobian;
  return {n.Magnitude(), gp_Vec(origin, p).Dot(n) / 3.0};
}

/// One side of the pair: its surface and the maps from the cover's parameters to its own.
struct Side {
  const BRepAdaptor_Surface* surface;
  const SurfaceMaps* maps;  ///< nullptr: the cover itself
  FaceIntegrals sum;
};

/// ∫ f(x, y) dy over the pieces `cuts` of a v interval, x and y in the cover's parameters: the
/// side's integrand at the mapped point, times the chain-rule factor u'(x)·v'(y).
FaceIntegrals along_v(const Side& side, double x, const std::vector<double>& cuts, const Rule& rule,
                      const gp_Pnt& origin) {
  FaceIntegrals out;
  const double gu = side.maps ? side.maps->u(x) : x;
  const double du = side.maps ? side.maps->u.derivative(x) : 1.0;
  for (std::size_t s = 0; s + 1 < cuts.size(); ++s) {
    const double mid = 0.5 * (cuts[s] + cuts[s + 1]), half = 0.5 * (cuts[s + 1] - cuts[s]);
    for (std::size_t k = 0; k < rule.x.size(); ++k) {
      const double y = mid + half * rule.x[k];
      const double hv = side.maps ? side.maps->v(y) : y;
      const double dv = side.maps ? side.maps->v.derivative(y) : 1.0;
      const Density f = density(*side.surface, gu, hv, du * dv, origin);
      out.area += half * rule.w[k] * f.area;
      out.volume += half * rule.w[k] * f.volume;
    }
  }
  return out;
}

/// The inner integral ∫_{v_b}^{v} f(u, w) dw on every side, added with weight `w_du` × (−1) (Green).
void add_inner(std::span<Side> sides, const OuterNode& node, double v_base, const Breaks& vb, const Rule& rule,
               const gp_Pnt& origin, std::vector<double>& cuts) {
  double lo = v_base, hi = node.v, dir = 1.0;
  if (hi < lo) { std::swap(lo, hi); dir = -1.0; }
  if (!(hi > lo)) return;
  vb.pieces(lo, hi, cuts);
  for (Side& side : sides) {
    const FaceIntegrals inner = along_v(side, node.u, cuts, rule, origin);
    side.sum.area -= dir * node.w_du * inner.area;
    side.sum.volume -= dir * node.w_du * inner.volume;
  }
}

/// A face without wires: the tensor rule over the surface's bounds (nullopt when unbounded).
bool natural_integrals(std::span<Side> sides, const BRepAdaptor_Surface& cover, const SurfaceBreaks& sb,
                       const Rule& rule, const gp_Pnt& origin) {
  const double u0 = cover.FirstUParameter(), u1 = cover.LastUParameter();
  const double v0 = cover.FirstVParameter(), v1 = cover.LastVParameter();
  if (Precision::IsInfinite(u0) || Precision::IsInfinite(u1) || Precision::IsInfinite(v0) || Precision::IsInfinite(v1))
    return false;
  std::vector<double> ucuts, vcuts;
  sb.u.pieces(u0, u1, ucuts);
  sb.v.pieces(v0, v1, vcuts);
  for (Side& side : sides)
    for (std::size_t i = 0; i + 1 < ucuts.size(); ++i) {
      const double umid = 0.5 * (ucuts[i] + ucuts[i + 1]), uhalf = 0.5 * (ucuts[i + 1] - ucuts[i]);
      for (std::size_t a = 0; a < rule.x.size(); ++a) {
        const FaceIntegrals inner = along_v(side, umid + uhalf * rule.x[a], vcuts, rule, origin);
        side.sum.area += uhalf * rule.w[a] * inner.area;
        side.sum.volume += uhalf * rule.w[a] * inner.volume;
      }
    }
  return true;
}

/// The rule on `cover` and on every other side given; false when it does not apply.
bool integrate_sides(const TopoDS_Face& cover, std::span<Side> sides, const BRepAdaptor_Surface& cover_surface,
                     const SurfaceBreaks& sb, const Rule& rule, const gp_Pnt& origin) {
  const TopoDS_Face forward = TopoDS::Face(cover.Oriented(TopAbs_FORWARD));
  if (cover.NbChildren() == 0) return natural_integrals(sides, cover_surface, sb, rule, origin);
  std::vector<OuterNode> nodes;
  if (!boundary_nodes(forward, sb, ParameterBox::of(cover_surface), rule, nodes)) return false;
  if (nodes.empty()) return true;
  // The base line: the lowest boundary node, so that the inner integrals stay near the domain.
  double v_base = nodes.front().v;
  for (const OuterNode& n : nodes) v_base = std::min(v_base, n.v);
  std::vector<double> cuts;
  for (const OuterNode& n : nodes) add_inner(sides, n, v_base, sb.v, rule, origin, cuts);
  return true;
}

void finish(FaceIntegrals& x, const TopoDS_Face& f, bool with_volume) {
  if (f.Orientation() == TopAbs_REVERSED) x.volume = -x.volume;
  if (!with_volume || (f.Orientation() != TopAbs_FORWARD && f.Orientation() != TopAbs_REVERSED)) x.volume = 0;
}

}  // namespace

std::optional<PairedIntegrals> paired_integrals(const TopoDS_Face& cover, const TopoDS_Face& stego,
                                                const SurfaceMaps& maps, const gp_Pnt& origin, bool with_volume,
                                                int order) {
  const Rule* rule = rule_of(order);
  if (!rule) return std::nullopt;
  TopLoc_Location l0, l1;
  if (BRep_Tool::Surface(cover, l0).IsNull() || BRep_Tool::Surface(stego, l1).IsNull()) return std::nullopt;
  const BRepAdaptor_Surface s0(cover, Standard_False), s1(stego, Standard_False);
  const auto sb = breaks_of(s0);
  if (!sb || !maps_describe(s0, s1, maps)) return std::nullopt;
  Side sides[] = {{&s0, nullptr, {}}, {&s1, &maps, {}}};
  if (!integrate_sides(cover, sides, s0, *sb, *rule, origin)) return std::nullopt;
  PairedIntegrals out{sides[0].sum, sides[1].sum};
  finish(out.cover, cover, with_volume);
  finish(out.stego, stego, with_volume);
  return out;
}

std::optional<FaceIntegrals> face_integrals(const TopoDS_Face& face, const gp_Pnt& origin, bool with_volume, int order) {
  const Rule* rule = rule_of(order);
  if (!rule) return std::nullopt;
  TopLoc_Location l0;
  if (BRep_Tool::Surface(face, l0).IsNull()) return std::nullopt;
  const BRepAdaptor_Surface s0(face, Standard_False);
  const auto sb = breaks_of(s0);
  if (!sb) return std::nullopt;
  Side sides[] = {{&s0, nullptr, {}}};
  if (!integrate_sides(face, sides, s0, *sb, *rule, origin)) return std::nullopt;
  FaceIntegrals out = sides[0].sum;
  finish(out, face, with_volume);
  return out;
}

}  // namespace knotmark::brep
