// Embedding: every slot's Möbius map applied in place to its primitive, and every dependent pcurve,
// edge range and vertex parameter rewritten exactly (docs/brep.md, "Embedding").
#include <BRepTools.hxx>
#include <BinTools.hxx>
#include <BRep_Builder.hxx>
#include <BRep_TEdge.hxx>
#include <BRep_TVertex.hxx>
#include <BRep_Tool.hxx>
#include <Geom_RectangularTrimmedSurface.hxx>
#include <TColStd_Array1OfReal.hxx>
#include <TopoDS.hxx>
#include <TopoDS_Iterator.hxx>
#include <TopoDS_Vertex.hxx>

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <sstream>

#include "brep/embed_model.h"
#include "brep/model.h"
#include "brep/nurbs_convert.h"
#include "brep/occt_guard.h"

namespace knotmark {
namespace {

using brep::EdgeUse;
using brep::Primitive;

/// The maps of one primitive (identity where it has no slot).
struct PrimitiveMaps {
  MobiusMap u, v;
  bool has_u = false, has_v = false;
};

struct NewSurface {
  Handle(Geom_BSplineSurface) surface;
  KnotVector u, v;
  WeightGrid weights;
};
struct NewCurve {
  Handle(Geom_BSplineCurve) curve;
  KnotVector knots;
  WeightGrid weights;
};
struct NewPcurves {
  TopoDS_Edge edge;
  Handle(Geom_Surface) surface;  ///< the face's stored surface handle (the pcurve key)
  TopLoc_Location location;
  Handle(Geom2d_Curve) c1, c2;   ///< c2 set for a seam
  double first = 0, last = 0;    ///< the new pcurve range
};
struct NewRange {
  TopoDS_Edge edge;
  double first = 0, last = 0;
};
struct NewVertexParameter {
  TopoDS_Vertex vertex;
  TopoDS_Edge edge;
  double parameter = 0;
};
struct NewTrim {
  Handle(Geom_RectangularTrimmedSurface) trimmed;
  double u1 = 0, u2 = 0, v1 = 0, v2 = 0;
};

bool strictly_increasing(const std::vector<double>& k) {
  for (std::size_t i = 1; i < k.size(); ++i)
    if (!(k[i] > k[i - 1]) || !std::isfinite(k[i])) return false;
  return !k.empty() && std::isfinite(k.front());
}
bool positive(const std::vector<double>& w) {
  for (double x : w)
    if (!(x > 0) || !std::isfinite(x)) return false;
  return true;
}

Result<void> check_direction(const KnotVector& before, const KnotVector& after, const char* what) {
  if (after.knots.size() != before.knots.size() || after.mults != before.mults || !strictly_increasing(after.knots))
    return fail(Errc::internal, std::string("embed: reparameterized knots of a ") + what + " are not valid");
  return {};
}

TColStd_Array1OfReal to_array(const std::vector<double>& v) {
  TColStd_Array1OfReal a(1, int(v.size()));
  for (std::size_t i = 0; i < v.size(); ++i) a.SetValue(int(i) + 1, v[i]);
  return a;
}

/// The tolerance stored in the TShape: BRep_Tool::Tolerance returns at least Precision::Confusion(),
/// which would raise a smaller stored tolerance through UpdateEdge / UpdateVertex.
double stored_tolerance(const TopoDS_Edge& e) { return Handle(BRep_TEdge)::DownCast(e.TShape())->Tolerance(); }
double stored_tolerance(const TopoDS_Vertex& v) { return Handle(BRep_TVertex)::DownCast(v.TShape())->Tolerance(); }


/// A surface's parameter bounds as BRep_Tool::Surface(face) reports them (trimmed for an RTS).
struct UvBounds {
  double u1 = 0, u2 = 0, v1 = 0, v2 = 0;
};

/// Largest step keep_bound_sides mends, in units of rounding (epsilon × the direction's largest
/// bound): an image end point farther than this on the wrong side is no rounding and is left alone.
constexpr double bound_side_roundings = 8;

/// Puts each end point of a pcurve image on the same side of the stego's bounds (below, on, above)
/// as the cover's end point lies of the cover's bounds. The exact image keeps the side (the maps
/// are increasing and fix the bounds), but its rounding can land an end point 1 ulp inside a bound
/// exactly on it; OCCT 7.6 BRepTools::AddUVBounds clamps an edge's UV box to the surface bounds only
/// when the box straddles a bound (strict <), so such an edge outside the bounds would widen the
/// face's UV box, and BRepGProp_Gauss, which clamps every boundary point into that box, would
/// integrate another domain (docs/brep.md, "Area drift of a marked face": cornetta face 84).
/// `cover`: the pcurve as clamped on its range (its end poles are the end points the box starts from).
void keep_bound_sides(Nurbs& image, const Nurbs& cover_pcurve, const UvBounds& cover, const UvBounds& stego) {
  if (image.dim != 2 || cover_pcurve.dim != 2 || image.poles.size() < 4 || cover_pcurve.poles.size() < 4) return;
  auto side = [](double x, double bound) { return x < bound ? -1 : (x > bound ? 1 : 0); };
  // Rounding is relative to the magnitudes of the direction's parameters, not to the bound's own
  // (a bound at 0 has no ulp to speak of).
  const double u_scale = std::max(std::abs(stego.u1), std::abs(stego.u2));
  const double v_scale = std::max(std::abs(stego.v1), std::abs(stego.v2));
  auto keep = [&](double x, double& y, double bc, double bs, double scale) {
    const int want = side(x, bc);
    if (side(y, bs) == want) return;
    const double step = bound_side_roundings * std::numeric_limits<double>::epsilon() * std::max(scale, 1e-300);
    if (std::abs(y - bs) > step) return;
    y = want == 0 ? bs : std::nextafter(bs, want < 0 ? -HUGE_VAL : HUGE_VAL);
  };
  const std::size_t end = image.poles.size() - 2, cover_end = cover_pcurve.poles.size() - 2;
  for (auto [i, j] : {std::pair{std::size_t(0), std::size_t(0)}, std::pair{end, cover_end}}) {
    for (auto [bc, bs] : {std::pair{cover.u1, stego.u1}, std::pair{cover.u2, stego.u2}})
      keep(cover_pcurve.poles[j], image.poles[i], bc, bs, u_scale);
    for (auto [bc, bs] : {std::pair{cover.v1, stego.v1}, std::pair{cover.v2, stego.v2}})
      keep(cover_pcurve.poles[j + 1], image.poles[i + 1], bc, bs, v_scale);
  }
}

}  // namespace

Result<TopoDS_Shape> deep_copy(const TopoDS_Shape& shape) {
  return occt::guarded("deep_copy", [&]() -> Result<TopoDS_Shape> {
    if (shape.IsNull()) return fail(Errc::invalid_argument, "deep_copy: null shape");
    // BRepBuilderAPI_Copy un-shares instances that differ only by location (an assembly's three
    // instances became three parts), and the text BRep format prints 15 digits; the binary BRep
    // format keeps both the sharing and every double.
    std::stringstream buffer(std::ios::in | std::ios::out | std::ios::binary);
    BinTools::Write(shape, buffer, Standard_False, Standard_False, BinTools_FormatVersion_CURRENT);
    TopoDS_Shape copy;
    BinTools::Read(copy, buffer);
    if (copy.IsNull()) return fail(Errc::internal, "deep_copy: binary BRep round trip failed");
    return copy;
  });
}

Result<EmbedReport> embed(TopoDS_Shape& shape, std::span<const std::uint32_t> symbols, const OffsetCode& code) {
  return occt::guarded("embed", [&]() -> Result<EmbedReport> {
    if (shape.IsNull()) return fail(Errc::invalid_argument, "embed: null shape");
    auto discovered = brep::discover(shape, code);
    if (!discovered) return fail(discovered.error().code, discovered.error().message);
    return brep::embed_model(*discovered, shape, symbols, code);
  });
}

Result<EmbedReport> brep::embed_model(const brep::Model& model, TopoDS_Shape& shape,
                                      std::span<const std::uint32_t> symbols, const OffsetCode& code) {
  return occt::guarded("embed", [&]() -> Result<EmbedReport> {
    if (shape.IsNull()) return fail(Errc::invalid_argument, "embed: null shape");
    const CoverRecord& record = model.survey.record;
    if (record.slots.empty()) return fail(Errc::no_capacity, "embed: the shape has no B-spline slot");
    if (symbols.size() != record.slots.size())
      return fail(Errc::invalid_argument, "embed: " + std::to_string(symbols.size()) + " symbols for " +
                                              std::to_string(record.slots.size()) + " slots");

    // 1. Every symbol → offset → map (validates all symbols first).
    EmbedReport report;
    std::vector<PrimitiveMaps> maps(model.primitives.size());
    for (std::size_t i = 0; i < record.slots.size(); ++i) {
      const SlotRecord& slot = record.slots[i];
      auto offset = code.offset(symbols[i]);
      if (!offset) return fail(offset.error().code, "embed: slot " + std::to_string(i) + ": " + offset.error().message);
      const KnotVector& dir = slot_knots(record, slot);
      auto map = MobiusMap::with_offset(dir.domain(), reference_parameter(dir), *offset);
      if (!map) return fail(map.error().code, "embed: slot " + std::to_string(i) + ": " + map.error().message);
      report.maps.push_back(*map);
      report.offsets_rel.push_back(*offset);
      PrimitiveMaps& pm = maps[slot.primitive];
      if (slot.kind == SlotKind::surface_v) { pm.v = *map; pm.has_v = true; }
      else { pm.u = *map; pm.has_u = true; }
    }

    // 2. Build all new geometry before touching the shape.
    std::vector<NewSurface> new_surfaces;
    std::vector<NewCurve> new_curves;
    std::vector<NewTrim> new_trims;
    std::map<const TopoDS_TShape*, const MobiusMap*> curve_map_of_edge;  // edge TShape -> its curve's map
    std::map<const Standard_Transient*, const PrimitiveMaps*> maps_of_surface;
    for (std::size_t pi = 0; pi < model.primitives.size(); ++pi) {
      const Primitive& p = model.primitives[pi];
      const PrimitiveRecord& pr = record.primitives[pi];
      const PrimitiveMaps& pm = maps[pi];
      if (p.kind == PrimitiveKind::surface) {
        NewSurface ns{p.surface, pr.u, pr.v, pr.weights};
        if (pm.has_u) {
          auto r = reparameterize(pr.u, pm.u);
          if (!r) return fail(r.error().code, "embed: surface u: " + r.error().message);
          if (auto ok = check_direction(pr.u, r->knots, "surface"); !ok) return fail(ok.error().code, ok.error().message);
          auto w = apply_factors(ns.weights, Direction::u, r->weight_factors);
          if (!w) return fail(w.error().code, "embed: " + w.error().message);
          ns.u = r->knots;
          ns.weights = std::move(*w);
        }
        if (pm.has_v) {
          auto r = reparameterize(pr.v, pm.v);
          if (!r) return fail(r.error().code, "embed: surface v: " + r.error().message);
          if (auto ok = check_direction(pr.v, r->knots, "surface"); !ok) return fail(ok.error().code, ok.error().message);
          auto w = apply_factors(ns.weights, Direction::v, r->weight_factors);
          if (!w) return fail(w.error().code, "embed: " + w.error().message);
          ns.v = r->knots;
          ns.weights = std::move(*w);
        }
        if (!positive(ns.weights.w)) return fail(Errc::internal, "embed: non-positive surface weight");
        new_surfaces.push_back(std::move(ns));
        maps_of_surface[p.surface.get()] = &pm;
        for (const TopoDS_Face& f : p.faces) {
          TopLoc_Location loc;
          Handle(Geom_Surface) s = BRep_Tool::Surface(f, loc);
          while (auto rts = Handle(Geom_RectangularTrimmedSurface)::DownCast(s)) {
            double u1, u2, v1, v2;
            rts->Bounds(u1, u2, v1, v2);
            new_trims.push_back({rts, pm.has_u ? pm.u(u1) : u1, pm.has_u ? pm.u(u2) : u2,
                                 pm.has_v ? pm.v(v1) : v1, pm.has_v ? pm.v(v2) : v2});
            s = rts->BasisSurface();
          }
        }
      } else {
        auto r = reparameterize(pr.u, pm.u);
        if (!r) return fail(r.error().code, "embed: curve: " + r.error().message);
        if (auto ok = check_direction(pr.u, r->knots, "curve"); !ok) return fail(ok.error().code, ok.error().message);
        auto w = apply_factors(pr.weights, Direction::u, r->weight_factors);
        if (!w) return fail(w.error().code, "embed: " + w.error().message);
        if (!positive(w->w)) return fail(Errc::internal, "embed: non-positive curve weight");
        new_curves.push_back({p.curve, r->knots, std::move(*w)});
        for (const TopoDS_Edge& e : p.edges) curve_map_of_edge[e.TShape().get()] = &pm.u;
      }
    }

    // Pcurves: every stored pcurve of an edge use on a mapped surface or of a mapped edge, once per
    // (edge, surface, location) representation.
    std::vector<NewPcurves> new_pcurves;
    std::vector<NewRange> new_ranges;
    std::vector<NewVertexParameter> new_vertices;
    auto already = [&](const EdgeUse& u, const Handle(Geom_Surface)& s, const TopLoc_Location& loc) {
      for (const NewPcurves& n : new_pcurves)
        if (n.edge.IsSame(u.edge) && n.surface == s && n.location.IsEqual(loc)) return true;
      return false;
    };
    auto rewrite = [&](const EdgeUse& use) -> Result<void> {
      TopLoc_Location loc;
      const Handle(Geom_Surface)& s = BRep_Tool::Surface(use.face, loc);
      if (already(use, s, loc)) return {};
      const TopoDS_Edge fwd = TopoDS::Edge(use.edge.Oriented(TopAbs_FORWARD));
      const TopoDS_Edge rev = TopoDS::Edge(use.edge.Oriented(TopAbs_REVERSED));
      double f = 0, l = 0;
      Standard_Boolean stored = Standard_False;
      Handle(Geom2d_Curve) c1 = BRep_Tool::CurveOnSurface(fwd, s, loc, f, l, &stored);
      if (c1.IsNull() || !stored) return {};  // planes: computed on demand from the (new) 3D curve
      Handle(Geom2d_Curve) c2;
      if (BRep_Tool::IsClosed(use.edge, s, loc)) {
        double f2 = 0, l2 = 0;
        c2 = BRep_Tool::CurveOnSurface(rev, s, loc, f2, l2);
        if (c2 == c1) c2.Nullify();
      }
      auto cm = curve_map_of_edge.find(use.edge.TShape().get());
      const MobiusMap* g = cm == curve_map_of_edge.end() ? nullptr : cm->second;
      auto sm = maps_of_surface.find(brep::unwrap(s).get());
      const PrimitiveMaps* uv = sm == maps_of_surface.end() ? nullptr : sm->second;
      if (!g && !uv) return {};
      UvBounds cover_bounds, stego_bounds;
      s->Bounds(cover_bounds.u1, cover_bounds.u2, cover_bounds.v1, cover_bounds.v2);
      stego_bounds = cover_bounds;  // a B-spline keeps its end knots bit for bit
      if (uv && !Handle(Geom_RectangularTrimmedSurface)::DownCast(s).IsNull()) {
        // The trims as step 3 sets them.
        if (uv->has_u) stego_bounds.u1 = uv->u(cover_bounds.u1), stego_bounds.u2 = uv->u(cover_bounds.u2);
        if (uv->has_v) stego_bounds.v1 = uv->v(cover_bounds.v1), stego_bounds.v2 = uv->v(cover_bounds.v2);
      }
      auto image = [&](const Handle(Geom2d_Curve)& c) -> Result<Handle(Geom2d_Curve)> {
        auto n = brep::pcurve_to_nurbs(c, f, l);
        if (!n) return fail(n.error().code, "embed: " + n.error().message);
        Nurbs cur = *n;  // *n stays: its end points decide keep_bound_sides
        if (g) {
          auto r = reparameterize(cur, *g);
          if (!r) return fail(r.error().code, "embed: pcurve of a mapped edge: " + r.error().message);
          cur = std::move(*r);
        }
        if (uv && (uv->has_u || uv->has_v)) {
          auto r = map_pcurve(cur, uv->u, uv->v);
          if (!r) return fail(r.error().code, "embed: pcurve on a mapped surface: " + r.error().message);
          cur = std::move(*r);
          keep_bound_sides(cur, *n, cover_bounds, stego_bounds);
        }
        if (!positive(cur.weights) || !strictly_increasing(cur.knots.knots))
          return fail(Errc::internal, "embed: invalid pcurve image");
        return Handle(Geom2d_Curve)(brep::to_geom2d(cur));
      };
      NewPcurves np{use.edge, s, loc, {}, {}, g ? (*g)(f) : f, g ? (*g)(l) : l};
      auto n1 = image(c1);
      if (!n1) return fail(n1.error().code, n1.error().message);
      np.c1 = *n1;
      if (!c2.IsNull()) {
        auto n2 = image(c2);
        if (!n2) return fail(n2.error().code, n2.error().message);
        np.c2 = *n2;
      }
      new_pcurves.push_back(std::move(np));
      return {};
    };
    for (const Primitive& p : model.primitives) {
      for (const EdgeUse& use : p.uses)
        if (auto ok = rewrite(use); !ok) return fail(ok.error().code, ok.error().message);
      if (p.kind != PrimitiveKind::curve) continue;
      const MobiusMap& g = *curve_map_of_edge.at(p.edges.front().TShape().get());
      for (const TopoDS_Edge& e : p.edges) {
        double f = 0, l = 0;
        BRep_Tool::Range(e, f, l);
        new_ranges.push_back({e, g(f), g(l)});
        for (TopoDS_Iterator it(e, Standard_False, Standard_False); it.More(); it.Next()) {
          const TopoDS_Vertex v = TopoDS::Vertex(it.Value());
          new_vertices.push_back({v, e, g(BRep_Tool::Parameter(v, e))});
        }
      }
    }

    // 3. Apply: only setters whose preconditions were checked above (Geom setters do not check
    // their input and can leave a surface half-modified when they throw).
    for (const NewSurface& ns : new_surfaces) {
      Geom_BSplineSurface& s = *ns.surface;
      // A non-rational surface may carry a weight array of another size than its poles: OCCT's
      // SetVPeriodic/SetUOrigin/SetVOrigin (the STEP reader's periodic conversion) move the poles
      // and leave the unused weights as they were. Once SetWeightRow makes the surface rational,
      // that array is used, and Copy() (BRepCheck, the STEP writer) throws "Weights and Poles array
      // size mismatch". ExchangeUV allocates the weights by the poles' bounds; twice is the identity
      // on everything else (poles, knots, degrees, periodicity).
      if (!s.IsURational() && !s.IsVRational()) {
        s.ExchangeUV();
        s.ExchangeUV();
      }
      s.SetUKnots(to_array(ns.u.knots));
      s.SetVKnots(to_array(ns.v.knots));
      // Every row set explicitly, also for a surface that was non-rational.
      for (std::size_t i = 0; i < ns.weights.rows; ++i) {
        std::vector<double> row(ns.weights.w.begin() + std::ptrdiff_t(i * ns.weights.cols),
                                ns.weights.w.begin() + std::ptrdiff_t((i + 1) * ns.weights.cols));
        s.SetWeightRow(int(i) + 1, to_array(row));
      }
    }
    for (const NewCurve& nc : new_curves) {
      Geom_BSplineCurve& c = *nc.curve;
      c.SetKnots(to_array(nc.knots.knots));
      for (std::size_t i = 0; i < nc.weights.w.size(); ++i) c.SetWeight(int(i) + 1, nc.weights.w[i]);
    }
    for (const NewTrim& t : new_trims) t.trimmed->SetTrim(t.u1, t.u2, t.v1, t.v2);
    BRep_Builder builder;
    for (const NewRange& r : new_ranges) builder.Range(r.edge, r.first, r.last, Standard_True);
    for (const NewPcurves& np : new_pcurves) {
      const double tol = stored_tolerance(np.edge);
      if (np.c2.IsNull()) builder.UpdateEdge(np.edge, np.c1, np.surface, np.location, tol);
      else builder.UpdateEdge(np.edge, np.c1, np.c2, np.surface, np.location, tol);
      // UpdateEdge resets the pcurve range to the 3D range (BRep_Builder::UpdateCurves).
      builder.Range(np.edge, np.surface, np.location, np.first, np.last);
      ++report.pcurves_rewritten;
    }
    for (const NewVertexParameter& nv : new_vertices) {
      builder.UpdateVertex(nv.vertex, nv.parameter, nv.edge, stored_tolerance(nv.vertex));
      ++report.vertices_moved;
    }
    BRepTools::Clean(shape);
    return report;
  });
}

}  // namespace knotmark
