// One face's area before and after marking, computed by BRepGProp and by an independent quadrature
// (docs/brep.md, "Area drift of a marked face"): reads a STEP file as the brep corpus test does,
// marks a deep copy with seeded random symbols (the corpus test's rule), and for face FACE (its
// index in TopExp::MapShapes(shape, FACE), as check_mark reports it) prints the surface, every
// edge's pcurve, the wire's 2-D closure gaps and the areas.
//
// Usage: knotmark-face-area FILE FACE [SEED] [SUBDIVISIONS]   (FACE 0: list the faces whose
//   BRepGProp area moves by more than 1e-10 of the face)
//   SEED: the random symbols' seed (the brep corpus test uses 2001 + the file's index in the
//   sorted folder listing); SUBDIVISIONS: pieces per knot span of the quadrature (default 8).
//
// The independent area is Green's theorem as BRepGProp_Gauss writes it (area = ∮ F(u, v) dv with
// F(u, v) = ∫_{u0}^{u} |S_u × S_v|(σ, v) dσ), but with a fixed Gauss-Legendre rule of our own on
// every knot span, subdivided, so that nothing adapts: hand-written because no OCCT integrator
// lets one choose the base line u0 and the clamping separately, and those are what is measured.
// Three variants are printed on both shapes:
//   intrinsic: u0 = the surface's own first u parameter (a mark fixes the domain ends, so the
//              base lines of cover and stego are one curve in space), pcurves as they are;
//   occt base: u0 = BRepAdaptor_Surface(face).FirstUParameter() (BRepGProp_Face::Bounds, the face's
//              UV box from BRepTools::UVBounds), pcurves as they are;
//   occt:      that base, and every boundary point clamped into the UV box as BRepGProp_Gauss does.
// For a wire closed in UV every variant gives the same area; they differ by what the gaps and the
// clamping add, which is what a mark can change.

#include <BRepAdaptor_Surface.hxx>
#include <Bnd_Box2d.hxx>
#include <BndLib_Add2dCurve.hxx>
#include <BRepGProp_Domain.hxx>
#include <BRepGProp_Face.hxx>
#include <BRepGProp_Sinert.hxx>
#include <BRepTools.hxx>
#include <BRepTools_WireExplorer.hxx>
#include <BRep_Tool.hxx>
#include <Geom2dAdaptor_Curve.hxx>
#include <Geom2d_BSplineCurve.hxx>
#include <Geom2d_Curve.hxx>
#include <Geom2d_Line.hxx>
#include <Geom2d_TrimmedCurve.hxx>
#include <Geom2dConvert.hxx>
#include <BRep_Builder.hxx>
#include <GeomAdaptor_Surface.hxx>
#include <Geom_BSplineSurface.hxx>
#include <Geom_Curve.hxx>
#include <Geom_Surface.hxx>
#include <IFSelect_ReturnStatus.hxx>
#include <Message.hxx>
#include <Message_Messenger.hxx>
#include <Message_PrinterOStream.hxx>
#include <STEPControl_Controller.hxx>
#include <STEPControl_Reader.hxx>
#include <Standard_Failure.hxx>
#include <TColStd_Array1OfReal.hxx>
#include <TopExp.hxx>
#include <TopExp_Explorer.hxx>
#include <TopTools_IndexedMapOfShape.hxx>
#include <TopoDS.hxx>
#include <TopoDS_Face.hxx>
#include <TopoDS_Wire.hxx>
#include <math.hxx>
#include <math_Vector.hxx>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <random>
#include <string>
#include <vector>

#include "brep/refine_pcurves.h"
#include "knotmark/brep.h"

namespace {

/// Gauss-Legendre points per piece: exact for polynomials of degree 39, far beyond what the
/// rational integrands of one subdivided knot span need for 1e-15.
constexpr int gauss_points = 20;

struct Rule {
  std::vector<double> x, w;  ///< on [-1, 1]
};
Rule gauss_rule() {
  math_Vector p(1, gauss_points), w(1, gauss_points);
  math::GaussPoints(gauss_points, p);
  math::GaussWeights(gauss_points, w);
  Rule r;
  for (int i = 1; i <= gauss_points; ++i) {
    r.x.push_back(p(i));
    r.w.push_back(w(i));
  }
  return r;
}

/// The breaks of [a, b] (a < b): a, the knots strictly inside, b.
std::vector<double> breaks(double a, double b, const std::vector<double>& knots) {
  std::vector<double> out{a};
  for (double k : knots)
    if (k > a && k < b) out.push_back(k);
  out.push_back(b);
  return out;
}

/// ∫_a^b f over the knot spans, each cut into `pieces`, Gauss-Legendre on each piece.
template <class F>
double integrate(double a, double b, const std::vector<double>& knots, int pieces, const Rule& rule, F&& f) {
  if (a == b) return 0.0;
  const double sign = a < b ? 1.0 : -1.0;
  const std::vector<double> br = breaks(std::min(a, b), std::max(a, b), knots);
  double sum = 0;
  for (std::size_t s = 0; s + 1 < br.size(); ++s) {
    const double h = (br[s + 1] - br[s]) / pieces;
    for (int p = 0; p < pieces; ++p) {
      const double lo = br[s] + p * h, mid = lo + 0.5 * h, half = 0.5 * h;
      double piece = 0;
      for (std::size_t i = 0; i < rule.x.size(); ++i) piece += rule.w[i] * f(mid + half * rule.x[i]);
      sum += piece * half;
    }
  }
  return sign * sum;
}

std::vector<double> knots_of(const TColStd_Array1OfReal& a) {
  std::vector<double> v;
  for (int i = a.Lower(); i <= a.Upper(); ++i) v.push_back(a(i));
  return v;
}

struct Box {
  double u1, u2, v1, v2;
};

struct Variant {
  const char* name;
  bool occt_base, clamp;
  bool split_at_crossings = false;  ///< also cut the boundary where it crosses a surface knot line
};

/// Samples per pcurve span for finding where it crosses a knot line, and bisection steps.
constexpr int crossing_samples = 400;
constexpr int crossing_bisections = 60;

/// The parameters in (a, b) where the pcurve crosses an interior u or v knot line of the surface:
/// there the integrand of the boundary integral has a kink (the surface's derivatives jump), which
/// a Gauss rule over a span that contains it converges to slowly.
std::vector<double> knot_crossings(const Geom2d_Curve& c, double a, double b, const std::vector<double>& uknots,
                                   const std::vector<double>& vknots) {
  std::vector<double> out;
  auto scan = [&](const std::vector<double>& knots, bool along_u) {
    for (std::size_t i = 1; i + 1 < knots.size(); ++i) {
      auto side = [&](double t) {
        const gp_Pnt2d p = c.Value(t);
        return (along_u ? p.X() : p.Y()) - knots[i];
      };
      double t0 = a, s0 = side(a);
      for (int k = 1; k <= crossing_samples; ++k) {
        const double t1 = a + (b - a) * k / crossing_samples, s1 = side(t1);
        if ((s0 < 0) != (s1 < 0) && s0 != 0 && s1 != 0) {
          double lo = t0, hi = t1;
          for (int j = 0; j < crossing_bisections; ++j) {
            const double mid = 0.5 * (lo + hi);
            ((side(mid) < 0) == (s0 < 0) ? lo : hi) = mid;
          }
          out.push_back(0.5 * (lo + hi));
        }
        t0 = t1;
        s0 = s1;
      }
    }
  };
  scan(uknots, true);
  scan(vknots, false);
  return out;
}

/// Green's theorem over the face's wires (the face taken FORWARD, edges as oriented in it, as
/// BRepGProp_Domain and BRepGProp_Face::Load do).
double green_area(const TopoDS_Face& face, const Variant& how, int pieces, const Rule& rule) {
  const TopoDS_Face f = TopoDS::Face(face.Oriented(TopAbs_FORWARD));
  TopLoc_Location loc;
  const Handle(Geom_Surface) s = BRep_Tool::Surface(f, loc);
  GeomAdaptor_Surface surface(s);
  double su1, su2, sv1, sv2;
  s->Bounds(su1, su2, sv1, sv2);
  BRepAdaptor_Surface occt(f);
  const Box box{occt.FirstUParameter(), occt.LastUParameter(), occt.FirstVParameter(), occt.LastVParameter()};
  const double u0 = how.occt_base ? box.u1 : su1;
  std::vector<double> uknots, vknots;
  if (auto b = Handle(Geom_BSplineSurface)::DownCast(surface.Surface())) {
    TColStd_Array1OfReal k(1, b->NbUKnots()), l(1, b->NbVKnots());
    b->UKnots(k);
    b->VKnots(l);
    uknots = knots_of(k);
    vknots = knots_of(l);
  }
  auto density = [&](double u, double v) {
    gp_Pnt p;
    gp_Vec du, dv;
    surface.D1(u, v, p, du, dv);
    return du.Crossed(dv).Magnitude();
  };
  double area = 0;
  for (TopExp_Explorer ex(f, TopAbs_EDGE); ex.More(); ex.Next()) {
    const TopoDS_Edge e = TopoDS::Edge(ex.Current());
    double a = 0, b = 0;
    Handle(Geom2d_Curve) c = BRep_Tool::CurveOnSurface(e, f, a, b);
    if (c.IsNull()) continue;
    std::vector<double> tknots;
    if (auto bc = Handle(Geom2d_BSplineCurve)::DownCast(c)) {
      TColStd_Array1OfReal k(1, bc->NbKnots());
      bc->Knots(k);
      tknots = knots_of(k);
    }
    if (how.split_at_crossings) {
      const std::vector<double> more = knot_crossings(*c, a, b, uknots, vknots);
      tknots.insert(tknots.end(), more.begin(), more.end());
      std::sort(tknots.begin(), tknots.end());
    }
    const double sign = e.Orientation() == TopAbs_REVERSED ? -1.0 : 1.0;
    area += sign * integrate(a, b, tknots, pieces, rule, [&](double t) {
      gp_Pnt2d uv;
      gp_Vec2d d;
      c->D1(t, uv, d);
      double u = uv.X(), v = uv.Y();
      if (how.clamp) {
        u = std::clamp(u, box.u1, box.u2);
        v = std::clamp(v, box.v1, box.v2);
      }
      return d.Y() * integrate(u0, u, uknots, pieces, rule, [&](double x) { return density(x, v); });
    });
  }
  return area;
}

/// BRepGProp's adaptive area of one face (as check_mark integrates it).
double gprop_area(const TopoDS_Face& f, double eps) {
  BRepGProp_Face bf(f);
  BRepGProp_Domain bd(f);
  BRepGProp_Sinert g;
  g.SetLocation(gp_Pnt(0, 0, 0));
  g.Perform(bf, bd, eps);
  return g.Mass();
}

/// A copy of `face` whose pcurves the caller rewrites: `edit` gets each edge of the copy (FORWARD
/// face) with its index in TopExp_Explorer order and returns the new pcurve (null: keep it).
template <class Edit>
TopoDS_Face edited_copy(const TopoDS_Face& face, Edit&& edit) {
  auto copy = knotmark::deep_copy(face);
  if (!copy) return {};
  const TopoDS_Face f = TopoDS::Face(copy->Oriented(TopAbs_FORWARD));
  BRep_Builder builder;
  int k = 0;
  for (TopExp_Explorer ex(f, TopAbs_EDGE); ex.More(); ex.Next(), ++k) {
    const TopoDS_Edge e = TopoDS::Edge(ex.Current().Oriented(TopAbs_FORWARD));
    if (BRep_Tool::IsClosed(e, f)) continue;  // seams: not edited here
    double a = 0, b = 0;
    Handle(Geom2d_Curve) c = BRep_Tool::CurveOnSurface(e, f, a, b);
    if (c.IsNull()) continue;
    Handle(Geom2d_Curve) n = edit(k, c, a, b, f);
    if (n.IsNull()) continue;
    builder.UpdateEdge(e, n, f, BRep_Tool::Tolerance(e));
    builder.Range(e, f, a, b);
  }
  return TopoDS::Face(copy->Oriented(face.Orientation()));
}

/// The pcurve as a B-spline of degree `degree` (exact: same parameter, same points), or null.
Handle(Geom2d_Curve) elevated(const Handle(Geom2d_Curve)& c, double a, double b, int degree) {
  Handle(Geom2d_BSplineCurve) bs = Handle(Geom2d_BSplineCurve)::DownCast(c->Copy());
  if (bs.IsNull()) {
    if (c->IsKind(STANDARD_TYPE(Geom2d_Line))) bs = Geom2dConvert::CurveToBSplineCurve(new Geom2d_TrimmedCurve(c, a, b));
    if (bs.IsNull()) return {};
  }
  if (bs->Degree() < degree) bs->IncreaseDegree(degree);
  return bs;
}

const char* orientation(TopAbs_Orientation o) {
  switch (o) {
    case TopAbs_FORWARD: return "F";
    case TopAbs_REVERSED: return "R";
    case TopAbs_INTERNAL: return "I";
    default: return "E";
  }
}

void describe(const char* side, const TopoDS_Face& face) {
  const TopoDS_Face f = TopoDS::Face(face.Oriented(TopAbs_FORWARD));
  TopLoc_Location loc;
  const Handle(Geom_Surface) s = BRep_Tool::Surface(f, loc);
  double su1, su2, sv1, sv2;
  s->Bounds(su1, su2, sv1, sv2);
  BRepAdaptor_Surface occt(f);
  std::printf("[%s] surface %s, bounds u [%.17g, %.17g] v [%.17g, %.17g], face orientation %s\n", side,
              s->DynamicType()->Name(), su1, su2, sv1, sv2, orientation(face.Orientation()));
  if (auto b = Handle(Geom_BSplineSurface)::DownCast(s))
    std::printf("[%s]   degree %d x %d, knots %d x %d, poles %d x %d, rational %d/%d\n", side, b->UDegree(),
                b->VDegree(), b->NbUKnots(), b->NbVKnots(), b->NbUPoles(), b->NbVPoles(), int(b->IsURational()),
                int(b->IsVRational()));
  std::printf("[%s]   UV box (BRepGProp_Face::Bounds) u [%.17g, %.17g] v [%.17g, %.17g]\n", side,
              occt.FirstUParameter(), occt.LastUParameter(), occt.FirstVParameter(), occt.LastVParameter());
  int wire = 0;
  for (TopExp_Explorer w(f, TopAbs_WIRE); w.More(); w.Next(), ++wire) {
    double worst_gap = 0;
    gp_Pnt2d first_start, prev_end;
    bool first = true;
    int k = 0;
    for (BRepTools_WireExplorer we(TopoDS::Wire(w.Current()), f); we.More(); we.Next(), ++k) {
      const TopoDS_Edge e = we.Current();
      double a = 0, b = 0;
      Handle(Geom2d_Curve) c = BRep_Tool::CurveOnSurface(e, f, a, b);
      double ca = 0, cb = 0;
      Handle(Geom_Curve) c3 = BRep_Tool::Curve(e, ca, cb);
      if (c.IsNull()) {
        std::printf("[%s]   wire %d edge %d: no pcurve\n", side, wire, k);
        continue;
      }
      gp_Pnt2d p0 = c->Value(a), p1 = c->Value(b);
      if (e.Orientation() == TopAbs_REVERSED) std::swap(p0, p1);
      // How far the pcurve leaves the surface's parameter range (sampled).
      double out = 0;
      for (int i = 0; i <= 200; ++i) {
        const gp_Pnt2d p = c->Value(a + (b - a) * i / 200.0);
        out = std::max({out, su1 - p.X(), p.X() - su2, sv1 - p.Y(), p.Y() - sv2});
      }
      double box_out = 0;
      for (int i = 0; i <= 200; ++i) {
        const gp_Pnt2d p = c->Value(a + (b - a) * i / 200.0);
        box_out = std::max({box_out, occt.FirstUParameter() - p.X(), p.X() - occt.LastUParameter(),
                            occt.FirstVParameter() - p.Y(), p.Y() - occt.LastVParameter()});
      }
      // The edge's box as BRepTools::AddUVBounds starts from it, before clamping to the surface.
      Bnd_Box2d edge_box;
      BndLib_Add2dCurve::Add(c, a, b, 0., edge_box);
      double bx0 = 0, by0 = 0, bx1 = 0, by1 = 0;
      if (!edge_box.IsVoid()) edge_box.Get(bx0, by0, bx1, by1);
      std::printf("[%s]   wire %d edge %d: BndLib_Add2dCurve box u [%.17g, %.17g] v [%.17g, %.17g]\n", side, wire, k, bx0,
                  bx1, by0, by1);
      const double gap = first ? 0.0 : prev_end.Distance(p0);
      if (first) first_start = p0;
      worst_gap = std::max(worst_gap, gap);
      std::string kind = c->DynamicType()->Name();
      if (auto bc = Handle(Geom2d_BSplineCurve)::DownCast(c))
        kind += " deg " + std::to_string(bc->Degree()) + " knots " + std::to_string(bc->NbKnots()) +
                (bc->IsRational() ? " rational" : "");
      std::printf("[%s]   wire %d edge %d %s: %s [%.17g, %.17g], from (%.12g, %.12g) to (%.12g, %.12g), gap %.3g, "
                  "beyond surface bounds %.3g, beyond UV box %.3g, 3D %s, tol %.3g%s%s\n",
                  side, wire, k, orientation(e.Orientation()), kind.c_str(), a, b, p0.X(), p0.Y(), p1.X(), p1.Y(),
                  gap, std::max(out, 0.0), std::max(box_out, 0.0), c3.IsNull() ? "none" : c3->DynamicType()->Name(),
                  BRep_Tool::Tolerance(e), BRep_Tool::Degenerated(e) ? ", degenerated" : "",
                  BRep_Tool::IsClosed(e, f) ? ", seam" : "");
      prev_end = p1;
      first = false;
    }
    if (!first) worst_gap = std::max(worst_gap, prev_end.Distance(first_start));
    std::printf("[%s]   wire %d: %d edges, largest 2-D gap between consecutive edges %.3g\n", side, wire, k, worst_gap);
  }
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 3) {
    std::fprintf(stderr, "usage: %s FILE FACE [SEED] [SUBDIVISIONS]\n", argv[0]);
    return 1;
  }
  const int face_index = std::atoi(argv[2]);
  const std::uint32_t seed = argc > 3 ? std::uint32_t(std::strtoul(argv[3], nullptr, 10)) : 1;
  const int pieces = argc > 4 ? std::max(1, std::atoi(argv[4])) : 8;
  Message::DefaultMessenger()->RemovePrinters(STANDARD_TYPE(Message_PrinterOStream));
  try {
    STEPControl_Controller::Init();
    STEPControl_Reader reader;
    if (reader.ReadFile(argv[1]) != IFSelect_RetDone) {
      std::fprintf(stderr, "%s: not read\n", argv[1]);
      return 2;
    }
    reader.TransferRoots();
    TopoDS_Shape stego = reader.OneShape();
    auto sv = knotmark::survey(stego);
    auto cover = knotmark::deep_copy(stego);
    if (!sv || !cover) {
      std::fprintf(stderr, "survey or copy failed\n");
      return 2;
    }
    // The symbols exactly as tests/brep/brep_cycle.cpp draws them.
    const knotmark::OffsetCode code;
    std::mt19937 rng(seed);
    std::uniform_int_distribution<std::uint32_t> dist(0, (1u << code.bits) - 1);
    std::vector<std::uint32_t> symbols(sv->slots());
    for (auto& s : symbols) s = dist(rng);
    auto report = knotmark::embed(stego, symbols, code);
    if (!report) {
      std::fprintf(stderr, "embed: %s\n", report.error().message.c_str());
      return 2;
    }
    TopTools_IndexedMapOfShape f0, f1;
    TopExp::MapShapes(*cover, TopAbs_FACE, f0);
    TopExp::MapShapes(stego, TopAbs_FACE, f1);
    if (face_index == 0 && f0.Extent() == f1.Extent()) {
      // Every face whose BRepGProp area moves by more than the check's bound, relative to the face,
      // as is or on check_mark's copy with pcurves refined at the knot lines (refine_pcurves.h).
      // Last, the largest change refinement makes to a cover face (a broken copy would show here).
      double most_changed = 0;
      int most_changed_face = 0;
      for (int i = 1; i <= f0.Extent(); ++i) {
        const TopoDS_Face a = TopoDS::Face(f0(i)), b = TopoDS::Face(f1(i));
        const double x = gprop_area(a, 1e-10), y = gprop_area(b, 1e-10);
        const double rx = gprop_area(knotmark::brep::knot_line_refined(a), 1e-10);
        const double ry = gprop_area(knotmark::brep::knot_line_refined(b), 1e-10);
        if (std::abs(y - x) > 1e-10 * std::abs(x) || std::abs(ry - rx) > 1e-10 * std::abs(rx))
          std::printf("face %d: BRepGProp eps 1e-10 cover %.17g stego %.17g rel diff %.3g; refined pcurves: rel diff %.3g\n", i,
                      x, y, (y - x) / std::abs(x), (ry - rx) / std::abs(rx));
        if (std::abs(rx - x) > most_changed * std::abs(x)) most_changed = std::abs(rx - x) / std::abs(x), most_changed_face = i;
      }
      std::printf("refinement changes a cover face's area by at most %.3g (face %d)\n", most_changed, most_changed_face);
      return 0;
    }
    if (face_index < 1 || face_index > f0.Extent() || f0.Extent() != f1.Extent()) {
      std::fprintf(stderr, "face %d: out of range (%d / %d faces)\n", face_index, f0.Extent(), f1.Extent());
      return 2;
    }
    const TopoDS_Face a = TopoDS::Face(f0(face_index)), b = TopoDS::Face(f1(face_index));
    std::printf("%s face %d, seed %u, %zu slots\n", argv[1], face_index, seed, sv->slots());
    describe("cover", a);
    describe("stego", b);
    const Rule rule = gauss_rule();
    const Variant variants[] = {{"intrinsic", false, false}, {"occt base", true, false}, {"occt", true, true},
                                {"split", false, false, true}};
    for (const Variant& v : variants) {
      const double x = green_area(a, v, pieces, rule), y = green_area(b, v, pieces, rule);
      std::printf("green %-9s (%d pieces): cover %.17g stego %.17g rel diff %.3g\n", v.name, pieces, x, y,
                  (y - x) / std::abs(x));
    }
    double exact = 0;
    for (const Variant& v : variants) exact = green_area(a, v, pieces, rule);  // the last: split
    for (double eps : {1e-10, 1e-14}) {
      const double x = gprop_area(a, eps), y = gprop_area(b, eps);
      std::printf("BRepGProp eps %-6g: cover %.17g stego %.17g rel diff %.3g; against split: cover %.3g stego %.3g\n",
                  eps, x, y, (y - x) / std::abs(x), (x - exact) / std::abs(exact), (y - exact) / std::abs(exact));
      const double rx = gprop_area(knotmark::brep::knot_line_refined(a), eps);
      const double ry = gprop_area(knotmark::brep::knot_line_refined(b), eps);
      std::printf("  refined pcurves (check_mark): cover %.17g stego %.17g rel diff %.3g; against split: cover %.3g stego %.3g\n",
                  rx, ry, (ry - rx) / std::abs(rx), (rx - exact) / std::abs(exact), (ry - exact) / std::abs(exact));
    }
    // Swaps on the cover: each pcurve (then all) raised to the degree of its stego image, and all
    // pcurves with knots inserted where they cross a surface knot line (both exact).
    std::vector<int> stego_degree;
    for (TopExp_Explorer ex(TopoDS::Face(b.Oriented(TopAbs_FORWARD)), TopAbs_EDGE); ex.More(); ex.Next()) {
      double t0 = 0, t1 = 0;
      auto c = Handle(Geom2d_BSplineCurve)::DownCast(BRep_Tool::CurveOnSurface(TopoDS::Edge(ex.Current()),
                                                                              TopoDS::Face(b.Oriented(TopAbs_FORWARD)), t0, t1));
      stego_degree.push_back(c.IsNull() ? 0 : c->Degree());
    }
    auto report_swap = [&](const std::string& what, const TopoDS_Face& f) {
      if (f.IsNull()) return;
      const double x = gprop_area(f, 1e-14);
      std::printf("cover with %s: BRepGProp eps 1e-14 %.17g, against split %.3g, against stego %.3g\n", what.c_str(), x,
                  (x - exact) / std::abs(exact), (x - gprop_area(b, 1e-14)) / std::abs(exact));
    };
    const int edges = int(stego_degree.size());
    for (int k = -1; k < edges; ++k) {
      const TopoDS_Face f = edited_copy(a, [&](int i, const Handle(Geom2d_Curve)& c, double t0, double t1, const TopoDS_Face&) {
        return (k < 0 || i == k) && i < edges ? elevated(c, t0, t1, stego_degree[std::size_t(i)]) : Handle(Geom2d_Curve)();
      });
      report_swap(k < 0 ? std::string("every pcurve at the stego's degree") : "pcurve " + std::to_string(k) + " at degree " +
                  std::to_string(stego_degree[std::size_t(k)]), f);
    }
    const TopoDS_Face split = edited_copy(a, [&](int, const Handle(Geom2d_Curve)& c, double t0, double t1, const TopoDS_Face& f) {
      Handle(Geom2d_Curve) n = elevated(c, t0, t1, 0);
      auto bs = Handle(Geom2d_BSplineCurve)::DownCast(n);
      auto s = Handle(Geom_BSplineSurface)::DownCast(BRep_Tool::Surface(f));
      if (bs.IsNull() || s.IsNull()) return Handle(Geom2d_Curve)();
      TColStd_Array1OfReal uk(1, s->NbUKnots()), vk(1, s->NbVKnots());
      s->UKnots(uk);
      s->VKnots(vk);
      for (double t : knot_crossings(*bs, t0, t1, knots_of(uk), knots_of(vk))) bs->InsertKnot(t, 1, 0.0);
      return Handle(Geom2d_Curve)(bs);
    });
    report_swap("knots inserted where its pcurves cross a surface knot line", split);
  } catch (const Standard_Failure& e) {
    std::fprintf(stderr, "OCCT: %s\n", e.GetMessageString());
    return 2;
  }
  return 0;
}
