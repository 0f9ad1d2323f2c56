// The check's paired quadrature (lib/src/brep/quadrature.h). Given shapes built in code, When
// they are marked with seeded random symbols and checked by check_marked_model, Then the paired
// drifts are at rounding level, the rule agrees with OCCT's adaptive integrator on the cover, and
// a stego changed by far less than any tolerance is caught.
#include <gtest/gtest.h>

#include <BRepBuilderAPI_MakeEdge.hxx>
#include <BRepBuilderAPI_MakeFace.hxx>
#include <BRepBuilderAPI_MakeWire.hxx>
#include <BRepGProp.hxx>
#include <BRep_Tool.hxx>
#include <GProp_GProps.hxx>
#include <Geom_BSplineCurve.hxx>
#include <Geom_BSplineSurface.hxx>
#include <Geom2d_Line.hxx>
#include <Geom_Plane.hxx>
#include <TopExp.hxx>
#include <TopExp_Explorer.hxx>
#include <TopTools_IndexedMapOfShape.hxx>
#include <TColStd_Array1OfInteger.hxx>
#include <TColStd_Array1OfReal.hxx>
#include <TColgp_Array2OfPnt.hxx>
#include <TopoDS.hxx>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <string>

#include "brep/embed_model.h"
#include "brep/model.h"
#include "brep/quadrature.h"
#include "fixtures.h"
#include "knotmark/brep.h"

namespace knotmark::test {
namespace {

/// A faithful mark must agree to rounding: 1e-13 leaves two decades over the ~1e-15 seen.
constexpr double paired_drift_bound = 1e-13;
/// The paired rule against BRepGProp at eps 1e-12, relative to the face's area (the solid's volume).
/// Measured worst on these fixtures at order 8: 6.5e-9 (area of the face with holes); volume
/// 3e-16 on the loft, 1.8e-8 on the swept solid at every order from 8 up (its faces meet within
/// their tolerances, not exactly, and OCCT's per-face form of the divergence theorem is another
/// one, so the gaps count differently); 1e-7 leaves a decade and a half for other seeds of the fixtures, and is far finer than
/// any use of the rule's own values (the totals are denominators, the drifts compare node by node).
constexpr double rule_vs_adaptive_bound = 1e-7;

struct Marked {
  TopoDS_Shape cover, stego;
  brep::Model model;
  EmbedReport report;
};

/// Marks a copy of `shape` with seeded random symbols, as the pipeline does (deep copy as cover).
Marked mark(const TopoDS_Shape& shape, std::uint32_t seed) {
  std::printf("seed %u\n", seed);
  Marked m;
  auto cover = deep_copy(shape);
  EXPECT_TRUE(cover);
  m.cover = *cover;
  m.stego = shape;
  auto model = brep::discover(m.stego);
  EXPECT_TRUE(model);
  m.model = *model;
  std::mt19937 rng(seed);
  const OffsetCode code;
  std::vector<std::uint32_t> symbols(m.model.survey.record.slots.size());
  for (auto& s : symbols) s = std::uniform_int_distribution<std::uint32_t>(0, (1u << code.bits) - 1)(rng);
  auto report = brep::embed_model(m.model, m.stego, symbols, code);
  EXPECT_TRUE(report) << (report ? "" : report.error().message);
  if (report) m.report = *report;
  return m;
}

MarkCheck checked(const Marked& m, AreaIntegrator integrator = AreaIntegrator::paired,
                  std::vector<brep::FaceBlame>* blame = nullptr) {
  auto c = brep::check_marked_model(m.cover, m.stego, m.model, m.report.maps, blame, integrator);
  EXPECT_TRUE(c) << (c ? "" : c.error().message);
  return c ? *c : MarkCheck{};
}

/// Every face of `shape`: the rule's area against BRepGProp at eps 1e-12 (relative to the face), and
/// for a solid its volume (relative to the solid's; OCCT's Vinert uses another per-face form of the
/// divergence theorem, so only closed totals compare). Returns the worst of each (volume 0 without
/// a solid).
std::pair<double, double> rule_against_adaptive(const TopoDS_Shape& shape, const char* name, int order) {
  const gp_Pnt origin(0, 0, 0);
  double worst_area = 0, volume = 0;
  int faces = 0;
  for (TopExp_Explorer x(shape, TopAbs_FACE); x.More(); x.Next()) {
    const TopoDS_Face f = TopoDS::Face(x.Current());
    const auto q = brep::face_integrals(f, origin, true, order);
    EXPECT_TRUE(q) << name << ": the rule refused a face";
    if (!q) continue;
    ++faces;
    GProp_GProps a;
    BRepGProp::SurfaceProperties(f, a, 1e-12);
    worst_area = std::max(worst_area, std::abs(q->area - a.Mass()) / a.Mass());
    volume += q->volume;
  }
  TopTools_IndexedMapOfShape solids;
  TopExp::MapShapes(shape, TopAbs_SOLID, solids);
  double volume_rel = 0;
  if (solids.Extent() > 0) {
    GProp_GProps v;
    BRepGProp::VolumeProperties(shape, v, 1e-12);
    volume_rel = std::abs(volume - v.Mass()) / std::abs(v.Mass());
  }
  std::printf("%s, order %d, %d faces: rule vs adaptive(1e-12) worst face area %.2e, solid volume %.2e\n", name,
              order, faces, worst_area, volume_rel);
  EXPECT_GT(faces, 0);
  return {worst_area, volume_rel};
}

TEST(BrepQuadrature, RuleAgreesWithAdaptiveOnCovers) {
  // Given shapes with B-spline, trimmed, seamed and planar faces, When each face is integrated by
  // the rule alone, Then it agrees with BRepGProp's adaptive integrals; other orders shown to
  // document the choice of the default.
  const std::pair<const char*, TopoDS_Shape> shapes[] = {
      {"lofted", lofted_solid()}, {"swept", swept_solid()}, {"holes", face_with_holes()}, {"tube", closed_surface_face()}};
  for (const auto& [name, shape] : shapes) {
    for (int order : {4, 6, 12}) rule_against_adaptive(shape, name, order);
    const auto [area, volume] = rule_against_adaptive(shape, name, brep::paired_gauss_order);
    EXPECT_LE(area, rule_vs_adaptive_bound) << name;
    EXPECT_LE(volume, rule_vs_adaptive_bound) << name;
  }
}

void expect_paired_exact(const char* name, const TopoDS_Shape& shape, std::uint32_t seed) {
  SCOPED_TRACE(std::string(name) + ", seed " + std::to_string(seed));
  const Marked m = mark(shape, seed);
  const MarkCheck c = checked(m);
  std::printf("%s: faces compared %zu, paired %zu, area drift %.2e, volume drift %.2e\n", name, c.faces_compared,
              c.faces_paired, c.area_drift_rel, c.volume_drift_rel);
  EXPECT_EQ(c.integrator, AreaIntegrator::paired);
  EXPECT_GT(c.faces_compared, 0u);
  EXPECT_EQ(c.faces_paired, c.faces_compared) << c.summary();
  EXPECT_LE(c.area_drift_rel, paired_drift_bound) << c.summary();
  EXPECT_LE(c.volume_drift_rel, paired_drift_bound) << c.summary();
  EXPECT_EQ(c.area_noise_rel, 0.0);
  EXPECT_TRUE(c.passed()) << c.summary();
}

TEST(BrepQuadrature, LoftedSolidPairedDriftAtRounding) {
  for (std::uint32_t seed : {2001u, 2002u, 2003u}) expect_paired_exact("lofted", lofted_solid(), seed);
}

TEST(BrepQuadrature, TrimmedFaceWithHoles) { expect_paired_exact("holes", face_with_holes(), 2011); }

TEST(BrepQuadrature, FaceWithSeam) { expect_paired_exact("tube", closed_surface_face(), 2012); }

TEST(BrepQuadrature, PlaneFacesWithBsplineEdges) {
  // The swept solid's caps are planes bounded by B-spline edges: a curve mark changes them (their
  // pcurves), the rule integrates them with the identity maps.
  const TopoDS_Shape shape = swept_solid();
  int planes_with_bspline_edges = 0;
  for (TopExp_Explorer x(shape, TopAbs_FACE); x.More(); x.Next()) {
    TopLoc_Location loc;
    if (!BRep_Tool::Surface(TopoDS::Face(x.Current()), loc)->IsKind(STANDARD_TYPE(Geom_Plane))) continue;
    for (TopExp_Explorer e(x.Current(), TopAbs_EDGE); e.More(); e.Next()) {
      double a = 0, b = 0;
      const Handle(Geom_Curve) c = BRep_Tool::Curve(TopoDS::Edge(e.Current()), a, b);
      if (!c.IsNull() && brep::unwrap(c)->IsKind(STANDARD_TYPE(Geom_BSplineCurve))) {
        ++planes_with_bspline_edges;
        break;
      }
    }
  }
  ASSERT_GT(planes_with_bspline_edges, 0);
  expect_paired_exact("swept", shape, 2013);
}

TEST(BrepQuadrature, PcurvePastAShortEndSpanIsClamped) {
  // As on occt__trj7_b1-ec-214 face 311: the surface's last u span is 4e-7 long and the face's
  // boundary runs 5e-4 past it. Past its bounds a B-spline is the polynomial continuation of its
  // end span (here |S_u x S_v| grows by ~1e10): the rule must integrate along the path clamped
  // to the bounds, or its area is garbage on both sides, and so is the drift between them
  // (before the clamp: 77931 here against 75.13; BRepGProp itself gives 4e10 on this face).
  TColgp_Array2OfPnt poles(1, 5, 1, 4);
  for (int i = 1; i <= 5; ++i)
    for (int j = 1; j <= 4; ++j)
      poles(i, j) = gp_Pnt(10.0 * (i - 1) / 4.0, 10.0 * (j - 1) / 3.0, std::sin(0.7 * i) + 0.3 * std::cos(1.3 * j));
  TColStd_Array1OfReal uk(1, 3), vk(1, 2);
  TColStd_Array1OfInteger um(1, 3), vm(1, 2);
  const double u_last = 1.0 + 4e-7;
  uk(1) = 0; uk(2) = 1; uk(3) = u_last;
  um(1) = 4; um(2) = 1; um(3) = 4;
  vk(1) = 0; vk(2) = 1;
  vm(1) = 4; vm(2) = 4;
  Handle(Geom_BSplineSurface) s = new Geom_BSplineSurface(poles, uk, vk, um, vm, 3, 3);
  const gp_Pnt2d a(0.1, 0.1), b(u_last + 5e-4, 0.1), c(u_last + 5e-4, 0.9), d(0.1, 0.9);
  auto side = [&](const gp_Pnt2d& p, const gp_Pnt2d& q) {
    Handle(Geom2d_Line) l = new Geom2d_Line(p, gp_Dir2d(gp_Vec2d(p, q)));
    return BRepBuilderAPI_MakeEdge(l, s, 0.0, p.Distance(q)).Edge();
  };
  BRepBuilderAPI_MakeWire wire;
  wire.Add(side(a, b));
  wire.Add(side(b, c));
  wire.Add(side(c, d));
  wire.Add(side(d, a));
  BRepBuilderAPI_MakeFace make(s, wire.Wire(), true);
  ASSERT_TRUE(make.IsDone());
  const TopoDS_Face face = make.Face();
  const auto rule = brep::face_integrals(face, gp_Pnt(0, 0, 0), false);
  ASSERT_TRUE(rule);
  // Clamped, the face is the part of the patch with u in [0.1, u_last], v in [0.1, 0.9].
  GProp_GProps clamped;
  BRepGProp::SurfaceProperties(BRepBuilderAPI_MakeFace(s, 0.1, u_last, 0.1, 0.9, 1e-7).Face(), clamped, 1e-12);
  std::printf("past a short end span: rule %.12g, patch inside the bounds %.12g\n", rule->area, clamped.Mass());
  EXPECT_NEAR(rule->area, clamped.Mass(), rule_vs_adaptive_bound * clamped.Mass());
}

TEST(BrepQuadrature, AdaptiveStillSelectable) {
  const Marked m = mark(lofted_solid(), 2021);
  const MarkCheck c = checked(m, AreaIntegrator::adaptive);
  EXPECT_EQ(c.integrator, AreaIntegrator::adaptive);
  EXPECT_EQ(c.faces_paired, 0u);
  EXPECT_GT(c.faces_compared, 0u);
  EXPECT_LE(c.area_drift_rel, 1e-10) << c.summary();
  // And the paired check's totals are the rule's over the cover, as accurate as the rule (the
  // adaptive check's are OCCT's fixed order, up to 1e-5 off on B-spline faces).
  const MarkCheck p = checked(m);
  GProp_GProps a, v;
  BRepGProp::SurfaceProperties(m.cover, a, 1e-12);
  BRepGProp::VolumeProperties(m.cover, v, 1e-12);
  EXPECT_NEAR(p.area_before, a.Mass(), rule_vs_adaptive_bound * a.Mass());
  EXPECT_NEAR(p.volume_before, v.Mass(), rule_vs_adaptive_bound * v.Mass());
  EXPECT_NEAR(c.area_before, a.Mass(), 1e-5 * a.Mass());
}

TEST(BrepQuadrature, WrongMapCountRefused) {
  const Marked m = mark(lofted_solid(), 2022);
  std::vector<MobiusMap> fewer(m.report.maps.begin(), m.report.maps.end() - 1);
  auto c = brep::check_marked_model(m.cover, m.stego, m.model, fewer);
  ASSERT_FALSE(c);
  EXPECT_EQ(c.error().code, Errc::invalid_argument);
}

/// The first marked B-spline surface of the stego and the index of a face on it.
struct Target {
  Handle(Geom_BSplineSurface) surface;
  int face = 0;
};
Target first_marked_surface(const Marked& m) {
  TopTools_IndexedMapOfShape faces;
  TopExp::MapShapes(m.stego, TopAbs_FACE, faces);
  for (const SlotRecord& s : m.model.survey.record.slots) {
    if (s.kind == SlotKind::curve) continue;
    const brep::Primitive& p = m.model.primitives[s.primitive];
    for (int i = 1; i <= faces.Extent(); ++i)
      if (faces(i).TShape() == p.faces.front().TShape()) return {p.surface, i};
  }
  return {};
}

TEST(BrepQuadrature, PerturbedPoleIsDetected) {
  // Given a faithful mark, When one inner pole of a marked surface moves by 1e-9 of the model size
  // (far below every point tolerance), Then the paired drift shows it, well above its bound.
  Marked m = mark(lofted_solid(), 2031);
  const Target t = first_marked_surface(m);
  ASSERT_FALSE(t.surface.IsNull());
  const double size = brep::model_size(m.cover);
  const int i = (t.surface->NbUPoles() + 1) / 2, j = (t.surface->NbVPoles() + 1) / 2;
  gp_Pnt p = t.surface->Pole(i, j);
  // Along the surface normal there, so that the area and volume change at first order.
  double u0, u1, v0, v1;
  t.surface->Bounds(u0, u1, v0, v1);
  gp_Pnt q;
  gp_Vec su, sv;
  t.surface->D1(0.5 * (u0 + u1), 0.5 * (v0 + v1), q, su, sv);
  p.Translate(su.Crossed(sv).Normalized() * (1e-9 * size));
  t.surface->SetPole(i, j, p);
  const MarkCheck c = checked(m);
  std::printf("pole moved by 1e-9 of size: area drift %.2e, volume drift %.2e\n", c.area_drift_rel, c.volume_drift_rel);
  EXPECT_GT(std::max(c.area_drift_rel, c.volume_drift_rel), 100 * paired_drift_bound) << c.summary();
}

TEST(BrepQuadrature, ScaledWeightIsDetectedAndBlamed) {
  // Given a faithful mark, When one inner weight of a marked surface is scaled by 1 + 1e-9, Then
  // the paired drift shows it (a weight moves the surface less than a pole: ~1e-12 here, still
  // ten times the bound and a thousand times the faithful drift); scaled by 1 + 1e-4, the drift exceeds the bound and the face that
  // carries it is blamed (kind drift) with its surface's primitive.
  for (double factor : {1e-9, 1e-4}) {
    Marked m = mark(lofted_solid(), 2032);
    const Target t = first_marked_surface(m);
    ASSERT_FALSE(t.surface.IsNull());
    const int i = (t.surface->NbUPoles() + 1) / 2, j = (t.surface->NbVPoles() + 1) / 2;
    t.surface->SetWeight(i, j, t.surface->Weight(i, j) * (1 + factor));
    std::vector<brep::FaceBlame> blame;
    const MarkCheck c = checked(m, AreaIntegrator::paired, &blame);
    std::printf("weight scaled by 1 + %.0e: area drift %.2e, volume drift %.2e, %zu blamed\n", factor,
                c.area_drift_rel, c.volume_drift_rel, blame.size());
    EXPECT_GT(std::max(c.area_drift_rel, c.volume_drift_rel), 10 * paired_drift_bound) << c.summary();
    if (factor < 1e-6) continue;
    EXPECT_FALSE(c.passed());
    const bool blamed = std::any_of(blame.begin(), blame.end(), [&](const brep::FaceBlame& b) {
      return b.kind == brep::FaceBlame::Kind::drift && b.face == t.face;
    });
    EXPECT_TRUE(blamed) << c.summary();
  }
}

}  // namespace
}  // namespace knotmark::test
