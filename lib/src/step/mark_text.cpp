#include "step/mark_text.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <functional>
#include <optional>
#include <set>

namespace knotmark::step {
namespace {

/// A file knot and the knot OCCT read for it may differ by OCCT's merging of knots closer than
/// one ulp; anything further apart means the entity is not the one OCCT built the primitive from.
constexpr double knot_agreement_rel = 1e-14;

/// Pcurves map to degree 2q; OCCT holds degree ≤ 25.
constexpr int max_pcurve_degree = max_bspline_degree / 2;

/// A 2-D LINE has no range of its own; its B-spline image covers the surface domain widened by
/// this share of each side, which holds every use of the line on a face of that surface.
constexpr double line_domain_margin = 0.01;

/// A pcurve is written on its edge curve's parameter when S(p(t)) and C(t) agree to this share of
/// the surface net's box diagonal: far below any other parameterization's misfit, far above rounding.
constexpr double same_parameter_rel = 1e-6;

/// Poles closer than this share of the net's box diagonal coincide (a side collapsed to a point).
constexpr double collapsed_side_rel = 1e-9;

/// Referrers that use an entity's shape only, never its parameterization.
bool uses_shape_only(std::string_view type) {
  static const std::set<std::string_view> types = {
      "ADVANCED_FACE", "FACE_SURFACE", "STYLED_ITEM", "OVER_RIDING_STYLED_ITEM",
      "PRESENTATION_LAYER_ASSIGNMENT", "GEOMETRIC_SET", "GEOMETRIC_CURVE_SET", "EDGE_CURVE"};
  return types.count(type) > 0;
}

std::string params_error(std::uint64_t id, const char* what) {
  return "#" + std::to_string(id) + ": " + what;
}

Result<ParsedInstance> record_of(const Part21File& file, std::uint64_t id, std::string_view type) {
  return parse_typed(file, id, type);
}

std::uint64_t ref_param(const Record& r, std::size_t i) {
  return i < r.params.size() && r.params[i].kind == Param::Kind::ref ? r.params[i].ref : 0;
}

bool directions_agree(const KnotVector& file, const KnotVector& occt) {
  if (file.degree != occt.degree || file.mults != occt.mults || file.knots.size() != occt.knots.size()) return false;
  const double tol = knot_agreement_rel * std::max(1.0, std::abs(file.domain().length()));
  for (std::size_t i = 0; i < file.knots.size(); ++i)
    if (std::abs(file.knots[i] - occt.knots[i]) > tol) return false;
  return true;
}

// The pcurve chain PCURVE → DEFINITIONAL_REPRESENTATION → curve items, when every link is used by
// this pcurve alone (so that rewriting an item changes nothing else).
struct PcurveChain {
  std::uint64_t pcurve = 0, basis = 0, representation = 0;
  std::vector<std::uint64_t> items;
};

Result<PcurveChain> pcurve_chain(const Part21File& file, const References& refs, std::uint64_t pcurve) {
  auto p = record_of(file, pcurve, "PCURVE");
  if (!p) return Unexpected(p.error());
  const Record& pr = p->records.front();
  PcurveChain chain{pcurve, ref_param(pr, 1), ref_param(pr, 2), {}};
  if (!chain.basis || !chain.representation)
    return fail(Errc::parse_error, params_error(pcurve, "PCURVE without basis surface or representation"));
  if (refs.referrers(chain.representation).size() != 1)
    return fail(Errc::not_mobius_image, params_error(chain.representation, "representation shared by several pcurves"));
  auto d = record_of(file, chain.representation, "DEFINITIONAL_REPRESENTATION");
  if (!d) return Unexpected(d.error());
  const Record& dr = d->records.front();
  if (dr.params.size() < 2 || dr.params[1].kind != Param::Kind::list)
    return fail(Errc::parse_error, params_error(chain.representation, "representation without items"));
  for (const Param& item : dr.params[1].items) {
    if (item.kind != Param::Kind::ref) continue;
    if (refs.referrers(item.ref).size() != 1)
      return fail(Errc::not_mobius_image, params_error(item.ref, "pcurve geometry shared with other entities"));
    chain.items.push_back(item.ref);
  }
  return chain;
}

// What a pcurve item is: a 2-D B-spline we can map exactly, a LINE, or something else.
enum class ItemKind { bspline, line, other };

ItemKind item_kind(const Part21File& file, std::uint64_t id) {
  const InstanceRecord* inst = file.find(id);
  if (!inst) return ItemKind::other;
  if (is_bspline_with_knots(file, *inst)) return ItemKind::bspline;
  return file.type_name(*inst) == "LINE" ? ItemKind::line : ItemKind::other;
}

Result<void> check_pcurve_items(const Part21File& file, const PcurveChain& chain) {
  for (std::uint64_t item : chain.items) {
    switch (item_kind(file, item)) {
      case ItemKind::line: break;
      case ItemKind::bspline: {
        auto view = view_bspline(file, item);
        if (!view) return Unexpected(view.error());
        if (view->u.degree > max_pcurve_degree)
          return fail(Errc::not_mobius_image, params_error(item, "pcurve degree too high for an exact image"));
        break;
      }
      case ItemKind::other:
        return fail(Errc::not_mobius_image, params_error(item, "pcurve that has no exact image (not a B-spline or line)"));
    }
  }
  return {};
}

// A 2-D B-spline view with its control points read: the math layer's Nurbs.
Result<Nurbs> nurbs_of(const Part21File& file, const BsplineView& view) {
  Nurbs n;
  n.knots = view.u;
  n.dim = 2;
  for (std::size_t i = 0; i < view.v_count(); ++i) {
    auto xy = point_coordinates(file, view.control_points[0][i]);
    if (!xy) return Unexpected(xy.error());
    if (xy->size() != 2) return fail(Errc::not_mobius_image, params_error(view.id, "pcurve control point not 2-D"));
    n.poles.insert(n.poles.end(), xy->begin(), xy->end());
    n.weights.push_back(view.rational ? view.weights[0][i] : 1.0);
  }
  return n;
}

// A 2-D LINE p(t) = P + t·v (v = magnitude·D).
struct Line2d {
  double p[2], v[2];
  std::string name;  ///< the name token as written
};

Result<Line2d> line_of(const Part21File& file, std::uint64_t id) {
  auto line = record_of(file, id, "LINE");
  if (!line) return Unexpected(line.error());
  const Record& lr = line->records.front();
  auto point = point_coordinates(file, ref_param(lr, 1));
  auto vector = record_of(file, ref_param(lr, 2), "VECTOR");
  if (!point || !vector) return fail(Errc::parse_error, params_error(id, "LINE without point or vector"));
  const Record& vr = vector->records.front();
  auto direction = point_coordinates(file, ref_param(vr, 1));
  if (!direction || vr.params.size() < 3 || (vr.params[2].kind != Param::Kind::real && vr.params[2].kind != Param::Kind::integer) ||
      point->size() != 2 || direction->size() != 2)
    return fail(Errc::parse_error, params_error(id, "LINE that is not 2-D"));
  const double m = vr.params[2].real;
  return Line2d{{(*point)[0], (*point)[1]}, {m * (*direction)[0], m * (*direction)[1]},
                lr.params.empty() ? "''" : std::string(file.text(lr.params[0].text))};
}

// The parameters t where the line lies inside the surface domain du × dv widened by
// line_domain_margin.
Result<Interval> line_range(const Line2d& line, std::uint64_t id, Interval du, Interval dv) {
  const Interval box[2] = {du, dv};
  double t0 = -HUGE_VAL, t1 = HUGE_VAL;
  for (int k = 0; k < 2; ++k) {
    const double margin = line_domain_margin * box[k].length();
    const double lo = box[k].lo - margin, hi = box[k].hi + margin;
    if (line.v[k] == 0.0) {
      if (line.p[k] < lo || line.p[k] > hi) return fail(Errc::not_mobius_image, params_error(id, "LINE outside its surface"));
      continue;
    }
    double a = (lo - line.p[k]) / line.v[k], b = (hi - line.p[k]) / line.v[k];
    if (a > b) std::swap(a, b);
    t0 = std::max(t0, a);
    t1 = std::min(t1, b);
  }
  if (!(t0 < t1) || !std::isfinite(t0) || !std::isfinite(t1))
    return fail(Errc::not_mobius_image, params_error(id, "LINE does not cross its surface"));
  return Interval{t0, t1};
}

// The line as a degree-1 B-spline on the same parameter, over t.
Nurbs line_nurbs(const Line2d& line, Interval t) {
  Nurbs n;
  n.knots = {1, {t.lo, t.hi}, {2, 2}};
  n.dim = 2;
  n.poles = {line.p[0] + t.lo * line.v[0], line.p[1] + t.lo * line.v[1],
             line.p[0] + t.hi * line.v[0], line.p[1] + t.hi * line.v[1]};
  n.weights = {1.0, 1.0};
  return n;
}

// A B-spline entity's 3-D poles as a curve of homogeneous points (w·x, w·y, w·z, w) with unit
// weights, so that math's evaluate sums them the way the rational entity does. `row` picks the
// poles [row][j] of a surface along v, or a curve's poles (row 0).
Result<Nurbs> homogeneous_row(const Part21File& file, const BsplineView& view, std::size_t row, const KnotVector& knots) {
  Nurbs n;
  n.knots = knots;
  n.dim = 4;
  for (std::size_t j = 0; j < view.control_points[row].size(); ++j) {
    auto xyz = point_coordinates(file, view.control_points[row][j]);
    if (!xyz || xyz->size() != 3) return fail(Errc::parse_error, params_error(view.id, "control point not 3-D"));
    const double w = view.rational ? view.weights[row][j] : 1.0;
    n.poles.insert(n.poles.end(), {w * (*xyz)[0], w * (*xyz)[1], w * (*xyz)[2], w});
    n.weights.push_back(1.0);
  }
  return n;
}

std::array<double, 3> dehomogenize(const std::vector<double>& h) { return {h[0] / h[3], h[1] / h[3], h[2] / h[3]}; }

// An edge curve and a B-spline surface it lies on, parsed once for comparing them point by point.
struct EdgeOnSurface {
  std::vector<Nurbs> rows;  ///< the surface's pole rows along v, homogeneous
  KnotVector surface_u;
  Nurbs curve;              ///< the edge curve, homogeneous
  double tolerance = 0;     ///< same_parameter_rel of the surface net's box diagonal

  // Whether S(p(t)) = C(t) at the ends and the middle of C's domain, `p` being a pcurve written
  // on C's parameter: the pcurve then shares the edge curve's parameterization, and the curve's
  // map must carry it along (otherwise OCCT's reader finds the pair off by up to the map's
  // displacement, drops our pcurve and projects its own).
  bool traces(const std::function<std::array<double, 2>(double)>& p) const {
    const Interval domain = curve.knots.domain();
    for (double t : {domain.lo, 0.5 * (domain.lo + domain.hi), domain.hi}) {
      const std::array<double, 2> uv = p(t);
      Nurbs across{surface_u, 4, {}, std::vector<double>(rows.size(), 1.0)};
      for (const Nurbs& row : rows) {
        const std::vector<double> h = evaluate(row, uv[1]);
        if (h.size() != 4) return false;
        across.poles.insert(across.poles.end(), h.begin(), h.end());
      }
      const std::vector<double> hs = evaluate(across, uv[0]), hc = evaluate(curve, t);
      if (hs.size() != 4 || hc.size() != 4 || !(hs[3] > 0) || !(hc[3] > 0)) return false;
      const auto s = dehomogenize(hs), e = dehomogenize(hc);
      if (!(std::hypot(s[0] - e[0], s[1] - e[1], s[2] - e[2]) <= tolerance)) return false;
    }
    return true;
  }
};

std::optional<EdgeOnSurface> edge_on_surface(const Part21File& file, const BsplineView& surface, std::uint64_t curve_id) {
  auto view = view_bspline(file, curve_id);
  if (!view || surface.u_count() == 0) return std::nullopt;
  auto curve = homogeneous_row(file, *view, 0, view->u);
  if (!curve) return std::nullopt;
  EdgeOnSurface pair{{}, surface.u, std::move(*curve), 0};
  double lo[3] = {HUGE_VAL, HUGE_VAL, HUGE_VAL}, hi[3] = {-HUGE_VAL, -HUGE_VAL, -HUGE_VAL};
  for (std::size_t i = 0; i < surface.u_count(); ++i) {
    auto row = homogeneous_row(file, surface, i, surface.v);
    if (!row) return std::nullopt;
    for (std::size_t j = 0; j < row->weights.size(); ++j)
      for (int k = 0; k < 3; ++k) {
        const double x = row->poles[4 * j + k] / row->poles[4 * j + 3];
        lo[k] = std::min(lo[k], x), hi[k] = std::max(hi[k], x);
      }
    pair.rows.push_back(std::move(*row));
  }
  pair.tolerance = same_parameter_rel * std::hypot(hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]);
  return pair;
}

// The edge curve's map g moved onto a B-spline pcurve's own domain, when the pcurve is written on
// the curve's parameter moved affinely end to end, A(t) = α·t + β (domains [t0, t1] → [p0, p1], in
// either sense): then g_p = A∘g∘A⁻¹, again rational-linear. Otherwise none (the pcurve keeps its
// parameter, and the pair its mismatch: what OCCT's reader makes of it is unchanged).
std::optional<MobiusMap> transported_map(const EdgeOnSurface& pair, const Nurbs& pcurve, const MobiusMap& g) {
  const Interval t = pair.curve.knots.domain(), p = pcurve.knots.domain();
  for (const bool reversed : {false, true}) {
    const double alpha = (reversed ? p.lo - p.hi : p.hi - p.lo) / t.length();
    const double beta = (reversed ? p.hi : p.lo) - alpha * t.lo;
    const auto on_pcurve = [&](double u) {
      const std::vector<double> uv = evaluate(pcurve, alpha * u + beta);
      return uv.size() == 2 ? std::array<double, 2>{uv[0], uv[1]} : std::array<double, 2>{HUGE_VAL, HUGE_VAL};
    };
    if (!pair.traces(on_pcurve)) continue;
    const auto A = [&](double u) { return alpha * u + beta; };
    return MobiusMap::centred(A(g.centre()), A(g.centre_image()), g.slope(), g.kappa() / alpha);
  }
  return std::nullopt;
}

// `#id=( BOUNDED_CURVE() B_SPLINE_CURVE(..) ... REPRESENTATION_ITEM(name) );` in OCCT's layout,
// with new CARTESIAN_POINTs appended for its control points.
Result<std::string> new_curve_text(std::uint64_t id, std::string_view name, const Nurbs& n,
                                   SpliceWriter& writer, std::size_t& appended) {
  std::string points;
  for (std::size_t i = 0; i < n.weights.size(); ++i) {
    const std::uint64_t pid = writer.reserve_id();
    const std::string text = "#" + std::to_string(pid) + "=CARTESIAN_POINT('',(" + format_real(n.poles[2 * i]) +
                             "," + format_real(n.poles[2 * i + 1]) + "));";
    if (auto ok = writer.append(pid, text); !ok) return Unexpected(ok.error());
    ++appended;
    points += (i ? ",#" : "#") + std::to_string(pid);
  }
  auto join = [](const auto& values, auto format) {
    std::string out;
    for (std::size_t i = 0; i < values.size(); ++i) out += (i ? "," : "") + format(values[i]);
    return out;
  };
  return "#" + std::to_string(id) + "=( BOUNDED_CURVE() B_SPLINE_CURVE(" + std::to_string(n.knots.degree) + ",(" +
         points + "),.UNSPECIFIED.,.F.,.F.) B_SPLINE_CURVE_WITH_KNOTS((" +
         join(n.knots.mults, [](int m) { return std::to_string(m); }) + "),(" +
         join(n.knots.knots, format_real) + "),.UNSPECIFIED.) CURVE() GEOMETRIC_REPRESENTATION_ITEM() "
         "RATIONAL_B_SPLINE_CURVE((" + join(n.weights, format_real) + ")) REPRESENTATION_ITEM(" +
         std::string(name.empty() ? "''" : name) + ") );";
}

bool same_range(Interval a, Interval b) {
  const double tol = knot_agreement_rel * std::max({1.0, std::abs(a.length()), std::abs(b.length())});
  return std::abs(a.lo - b.lo) <= tol && std::abs(a.hi - b.hi) <= tol;
}

}  // namespace

bool singular_without_pcurves(const Part21File& file, const References& refs, std::uint64_t id) {
  const InstanceRecord* inst = file.find(id);
  if (!inst || !is_bspline_with_knots(file, *inst)) return false;
  for (std::uint64_t r : refs.referrers(id)) {
    const InstanceRecord* user = file.find(r);
    if (user && file.type_name(*user) == "PCURVE") return false;
  }
  auto view = view_bspline(file, id);
  if (!view || view->kind != BsplineKind::surface || view->pole_count() == 0) return false;
  std::vector<std::vector<std::array<double, 3>>> poles(view->u_count());
  double lo[3] = {HUGE_VAL, HUGE_VAL, HUGE_VAL}, hi[3] = {-HUGE_VAL, -HUGE_VAL, -HUGE_VAL};
  for (std::size_t i = 0; i < view->u_count(); ++i)
    for (std::size_t j = 0; j < view->v_count(); ++j) {
      auto xyz = point_coordinates(file, view->control_points[i][j]);
      if (!xyz || xyz->size() != 3) return false;
      poles[i].push_back({(*xyz)[0], (*xyz)[1], (*xyz)[2]});
      for (int k = 0; k < 3; ++k) lo[k] = std::min(lo[k], (*xyz)[k]), hi[k] = std::max(hi[k], (*xyz)[k]);
    }
  const double tol = collapsed_side_rel * std::hypot(hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]);
  auto same = [&](const std::array<double, 3>& a, const std::array<double, 3>& b) {
    return std::hypot(a[0] - b[0], a[1] - b[1], a[2] - b[2]) <= tol;
  };
  const std::size_t nu = view->u_count(), nv = view->v_count();
  auto row_collapsed = [&](std::size_t i) {
    for (std::size_t j = 1; j < nv; ++j)
      if (!same(poles[i][j], poles[i][0])) return false;
    return true;
  };
  auto column_collapsed = [&](std::size_t j) {
    for (std::size_t i = 1; i < nu; ++i)
      if (!same(poles[i][j], poles[0][j])) return false;
    return true;
  };
  return row_collapsed(0) || row_collapsed(nu - 1) || column_collapsed(0) || column_collapsed(nv - 1);
}

Result<void> splice_eligible(const Part21File& file, const References& refs, std::uint64_t id,
                             BsplineKind kind, const KnotVector& knots_u, const KnotVector* knots_v) {
  auto view = view_bspline(file, id);
  if (!view) return Unexpected(view.error());
  if (view->kind != kind) return fail(Errc::not_mobius_image, params_error(id, "not the kind of entity OCCT read"));
  if (auto ok = check_consistency(*view); !ok) return ok;
  if (!directions_agree(view->u, knots_u) || (knots_v && !directions_agree(view->v, *knots_v)))
    return fail(Errc::not_mobius_image, params_error(id, "knots differ from what OCCT read"));

  for (std::uint64_t r : refs.referrers(id)) {
    const InstanceRecord* inst = file.find(r);
    const std::string_view type = inst ? file.type_name(*inst) : std::string_view();
    if (uses_shape_only(type)) continue;
    if (kind == BsplineKind::surface && type == "PCURVE") {
      auto chain = pcurve_chain(file, refs, r);
      if (!chain) return Unexpected(chain.error());
      if (chain->basis != id) return fail(Errc::not_mobius_image, params_error(r, "pcurve uses the surface oddly"));
      if (auto ok = check_pcurve_items(file, *chain); !ok) return ok;
      continue;
    }
    if (kind == BsplineKind::curve && (type == "SURFACE_CURVE" || type == "SEAM_CURVE")) {
      auto sc = record_of(file, r, type);
      if (!sc || ref_param(sc->records.front(), 1) != id)
        return fail(Errc::not_mobius_image, params_error(r, "surface curve uses the curve oddly"));
      continue;
    }
    return fail(Errc::not_mobius_image,
                params_error(id, ("used by #" + std::to_string(r) + " " + std::string(type.empty() ? "(complex)" : type) +
                                  ", which may depend on its parameterization").c_str()));
  }
  return {};
}

Result<TextMark> mark_text(const Part21File& file, const References& refs,
                           const std::map<std::uint64_t, EntityMaps>& surfaces,
                           const std::map<std::uint64_t, MobiusMap>& curves, SpliceWriter& writer) {
  TextMark out;
  auto fail_at = [](std::uint64_t id, const Error& e) {
    return fail(e.code == Errc::parse_error ? Errc::parse_error : Errc::internal,
                "rewriting #" + std::to_string(id) + ": " + e.message);
  };

  // 1. The primitives themselves: new knots, weights times the maps' factors.
  auto rewrite = [&](std::uint64_t id, const std::optional<MobiusMap>& gu, const std::optional<MobiusMap>& gv) -> Result<void> {
    auto view = view_bspline(file, id);
    if (!view) return Unexpected(view.error());
    BsplineEdit edit;
    edit.weights.assign(view->u_count(), std::vector<double>(view->v_count(), 1.0));
    if (view->rational) edit.weights = view->weights;
    // A curve's one direction is its u, and its poles form one row along it.
    const bool curve = view->kind == BsplineKind::curve;
    if (gu) {
      auto r = reparameterize(view->u, *gu);
      if (!r) return Unexpected(r.error());
      edit.u_knots = r->knots.knots;
      for (std::size_t i = 0; i < edit.weights.size(); ++i)
        for (std::size_t j = 0; j < edit.weights[i].size(); ++j) edit.weights[i][j] *= r->weight_factors[curve ? j : i];
    }
    if (gv && !curve) {
      auto r = reparameterize(view->v, *gv);
      if (!r) return Unexpected(r.error());
      edit.v_knots = r->knots.knots;
      for (auto& row : edit.weights)
        for (std::size_t j = 0; j < row.size(); ++j) row[j] *= r->weight_factors[j];
    }
    auto text = format_bspline(file, *view, edit);
    if (!text) return Unexpected(text.error());
    if (auto ok = writer.replace(id, std::move(*text)); !ok) return ok;
    out.rewritten.push_back({std::move(*view), std::move(edit)});
    return {};
  };
  for (const auto& [id, maps] : surfaces)
    if (auto ok = rewrite(id, maps.u, maps.v); !ok) return fail_at(id, ok.error());
  for (const auto& [id, g] : curves)
    if (auto ok = rewrite(id, g, std::nullopt); !ok) return fail_at(id, ok.error());

  // 2. Pcurves: on a marked surface (exact degree-2q image), and of a marked edge curve when the
  // pcurve shares the curve's parameter range (then it shares its parameterization too).
  struct PcurveMaps {
    const EntityMaps* surface = nullptr;
    const MobiusMap* edge = nullptr;
    std::uint64_t edge_curve = 0;
    Interval edge_domain;
  };
  std::map<std::uint64_t, PcurveMaps> pcurves;
  for (const auto& [id, maps] : surfaces)
    for (std::uint64_t r : refs.referrers(id)) {
      const InstanceRecord* inst = file.find(r);
      if (inst && file.type_name(*inst) == "PCURVE") pcurves[r].surface = &maps;
    }
  for (const auto& [id, g] : curves) {
    auto curve = view_bspline(file, id);
    if (!curve) return fail_at(id, curve.error());
    for (std::uint64_t r : refs.referrers(id)) {
      const InstanceRecord* inst = file.find(r);
      const std::string_view type = inst ? file.type_name(*inst) : std::string_view();
      if (type != "SURFACE_CURVE" && type != "SEAM_CURVE") continue;
      auto sc = record_of(file, r, type);
      if (!sc || sc->records.front().params.size() < 3) continue;
      for (const Param& p : sc->records.front().params[2].items)
        if (p.kind == Param::Kind::ref) pcurves[p.ref].edge = &g, pcurves[p.ref].edge_curve = id,
                                        pcurves[p.ref].edge_domain = curve->u.domain();
    }
  }

  for (const auto& [pcurve, maps] : pcurves) {
    auto chain = pcurve_chain(file, refs, pcurve);
    if (!chain) {
      if (maps.surface) return fail_at(pcurve, chain.error());
      continue;  // an edge's pcurve that is not ours alone keeps its parameterization
    }
    // The basis: a B-spline surface (always, when it is marked), or a surface we cannot evaluate.
    auto basis = view_bspline(file, chain->basis);
    if (!basis && maps.surface) return fail_at(pcurve, basis.error());
    // The edge curve on that surface, parsed when a pcurve item first needs it.
    std::optional<EdgeOnSurface> edge_on_basis;
    bool edge_on_basis_read = false;
    const auto pair = [&]() -> const EdgeOnSurface* {
      if (!edge_on_basis_read) edge_on_basis = edge_on_surface(file, *basis, maps.edge_curve), edge_on_basis_read = true;
      return edge_on_basis ? &*edge_on_basis : nullptr;
    };
    bool changed = false;
    for (std::uint64_t item : chain->items) {
      const ItemKind kind = item_kind(file, item);
      bool item_changed = false;
      Result<Nurbs> n = fail(Errc::not_mobius_image, "no exact image");
      std::string name = "''";
      if (kind == ItemKind::bspline) {
        auto view = view_bspline(file, item);
        if (!view) return fail_at(item, view.error());
        name = std::string(view->name);
        n = nurbs_of(file, *view);
        if (n && maps.edge && same_range(view->u.domain(), maps.edge_domain)) {
          n = reparameterize(*n, *maps.edge);
          item_changed = true;
        } else if (n && maps.edge && basis) {
          // Written on another range: when it is the edge curve's parameter moved affinely onto the
          // pcurve's domain (end to end), the curve's map moved the same way carries it along.
          if (auto g = pair() ? transported_map(*pair(), *n, *maps.edge) : std::nullopt) {
            n = reparameterize(*n, *g);
            item_changed = true;
          }
        }
      } else if (kind == ItemKind::line && basis) {
        auto line = line_of(file, item);
        if (!line) return fail_at(item, line.error());
        name = line->name;
        auto range = line_range(*line, item, basis->u.domain(), basis->v.domain());
        if (!range) {
          if (maps.surface) return fail_at(item, range.error());
          continue;
        }
        // On the edge curve's own parameter, over its domain, the line follows the curve's map.
        const auto on_line = [&l = *line](double t) { return std::array<double, 2>{l.p[0] + t * l.v[0], l.p[1] + t * l.v[1]}; };
        if (maps.edge && range->lo <= maps.edge_domain.lo && maps.edge_domain.hi <= range->hi && pair() &&
            pair()->traces(on_line)) {
          n = reparameterize(line_nurbs(*line, maps.edge_domain), *maps.edge);
          item_changed = true;
        } else if (maps.surface) {
          n = line_nurbs(*line, *range);
        } else {
          continue;
        }
      } else if (!maps.surface) {
        continue;  // an edge pcurve we cannot reparameterize exactly: its trace is unchanged anyway
      }
      if (!n) return fail_at(item, n.error());
      if (maps.surface) {
        n = map_pcurve(*n, maps.surface->u.value_or(MobiusMap()), maps.surface->v.value_or(MobiusMap()));
        if (!n) return fail_at(item, n.error());
        item_changed = true;
      }
      if (!item_changed) continue;
      changed = true;
      auto text = new_curve_text(item, name, *n, writer, out.instances_appended);
      if (!text) return fail_at(item, text.error());
      if (auto ok = writer.replace(item, std::move(*text)); !ok) return fail_at(item, ok.error());
    }
    out.pcurves_rewritten += changed;
  }
  return out;
}

}  // namespace knotmark::step
