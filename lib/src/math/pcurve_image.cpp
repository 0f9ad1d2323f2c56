// Exact pcurve images, so that SameParameter still holds after a surface map. A pcurve c(t) = (X/W, Y/W) under (u, v) → (gu(u), gv(v))
// with g(u) = s0 + α·(u − u0)/(1 + κ·(u − u0)) becomes, with PU = X − u0u·W, PV = Y − u0v·W,
// Qu = W + κu·PU and Qv = W + κv·PV (all splines of degree q on the same knots):
//   u' = s0u + αu·(PU·Qv)/(Qu·Qv),   v' = s0v + αv·(PV·Qu)/(Qu·Qv),
// a rational B-spline of degree 2q on the same parameter t. (The products
// X' = (aX + bW)(c'Y + d'W), Y' = (a'Y + b'W)(cX + dW), W' = (cX + dW)(c'Y + d'W), written around
// centres u0u, u0v on the curve so that coordinates far from 0 keep their digits.)
//
// Products are formed per Bézier piece (Bernstein product). The product of two C^(q−m) pieces is
// C^(q−m), so it lives in the space with interior multiplicity q + m; instead of knot removal
// (Piegl & Tiller A5.8, which needs a tolerance), each coefficient of that space is computed
// directly as the blossom of the product piece at its knots τ_{i+1..i+2q} — exact in exact
// arithmetic, no tolerance. The piece used for a coefficient is the one of its support that needs
// the least extrapolation. If a reduced-space weight comes out non-positive (possible in principle:
// coarse coefficients are not convex combinations of fine ones), the full multiplicity 2q is kept,
// whose weights are products of positive Bernstein coefficients.
#include <algorithm>
#include <array>
#include <cassert>
#include <cmath>
#include <string>

#include "math/bspline.h"

namespace knotmark {
namespace {

constexpr int components = 3;  // PU·Qv, PV·Qu, Qu·Qv (or PU, PV, W before the product)

struct Piece {
  double a = 0.0, b = 0.0;
  std::vector<double> coeffs;  // (degree + 1) × components
};

double binomial(int n, int k) {
  double r = 1.0;
  for (int i = 1; i <= k; ++i) r = r * double(n - k + i) / double(i);
  return r;
}

/// Blossom of a Bézier piece (any degree) at args, by de Casteljau with one argument per level.
std::array<double, components> bezier_blossom(const Piece& piece, std::span<const double> args) {
  const std::size_t degree = args.size();
  std::vector<double> c = piece.coeffs;
  for (std::size_t r = 1; r <= degree; ++r) {
    const double lambda = (args[r - 1] - piece.a) / (piece.b - piece.a);
    for (std::size_t j = 0; j + r <= degree; ++j)
      for (std::size_t k = 0; k < components; ++k)
        c[j * components + k] = (1.0 - lambda) * c[j * components + k] + lambda * c[(j + 1) * components + k];
  }
  return {c[0], c[1], c[2]};
}

/// The image's coefficients in the space of degree 2q with the given breakpoints and interior
/// multiplicities (ends 2q+1), from the product pieces.
std::vector<double> coefficients(const std::vector<Piece>& pieces, const std::vector<double>& breaks,
                                 const std::vector<int>& mults, int degree, std::vector<double>& flat) {
  flat.clear();
  for (std::size_t k = 0; k < breaks.size(); ++k)
    for (int r = 0; r < mults[k]; ++r) flat.push_back(breaks[k]);
  const std::size_t d = static_cast<std::size_t>(degree);
  const std::size_t n = flat.size() - d - 1;
  std::vector<double> out(n * components);
  for (std::size_t i = 0; i < n; ++i) {
    const std::span<const double> args(flat.data() + i + 1, d);
    // Pieces inside the support [τ_i, τ_{i+2q+1}]; pick the least extrapolating one.
    std::size_t best = pieces.size();
    double best_reach = 0.0;
    for (std::size_t s = 0; s < pieces.size(); ++s) {
      if (pieces[s].a < flat[i] || pieces[s].b > flat[i + d + 1]) continue;
      double reach = 0.0;
      for (double x : args)
        reach = std::max(reach, std::abs((x - pieces[s].a) / (pieces[s].b - pieces[s].a) - 0.5));
      if (best == pieces.size() || reach < best_reach) {
        best = s;
        best_reach = reach;
      }
    }
    assert(best < pieces.size());  // every basis function's support holds a non-empty span
    const auto value = bezier_blossom(pieces[best], args);
    for (std::size_t k = 0; k < components; ++k) out[i * components + k] = value[k];
  }
  return out;
}

}  // namespace

Result<Nurbs> map_pcurve(const Nurbs& curve, const MobiusMap& gu, const MobiusMap& gv) {
  if (auto ok = detail::check_curve(curve); !ok) return Unexpected(ok.error());
  if (curve.dim != 2) return fail(Errc::invalid_argument, "a pcurve has dimension 2");
  const int q = curve.knots.degree;
  const Interval dom = curve.knots.domain();
  std::vector<double> breaks{dom.lo};
  std::vector<int> interior_mults;
  for (std::size_t i = 0; i < curve.knots.knots.size(); ++i) {
    const double u = curve.knots.knots[i];
    if (!(u > dom.lo && u < dom.hi)) continue;
    if (curve.knots.mults[i] > q)
      return fail(Errc::invalid_argument, "a pcurve must be continuous (interior multiplicity ≤ degree)");
    breaks.push_back(u);
    interior_mults.push_back(curve.knots.mults[i]);
  }
  breaks.push_back(dom.hi);

  if (gu.is_affine() && gv.is_affine()) {
    // An affine map of the plane commutes with rational B-splines: map the poles.
    Nurbs out = curve;
    for (std::size_t i = 0; i < out.weights.size(); ++i) {
      out.poles[2 * i] = gu(out.poles[2 * i]);
      out.poles[2 * i + 1] = gv(out.poles[2 * i + 1]);
    }
    return out;
  }
  if (2 * q > max_bspline_degree)
    return fail(Errc::invalid_argument, "the image would exceed degree " + std::to_string(max_bspline_degree));

  // Centre both maps at the curve's start point, where the denominators are 1.
  const std::vector<double> start = evaluate(curve, dom.lo);
  const MobiusMap mu = gu.centred_at(start[0]);
  const MobiusMap mv = gv.centred_at(start[1]);
  for (const MobiusMap* m : {&mu, &mv})
    if (!std::isfinite(m->slope()) || !std::isfinite(m->kappa()) || !std::isfinite(m->centre_image()))
      return fail(Errc::pole_in_domain, "a map's pole is at the pcurve's start");

  // (PU, PV, W) per pole, then Bézier pieces of PU·Qv, PV·Qu, Qu·Qv.
  const std::size_t n = curve.knots.pole_count();
  std::vector<double> base(n * components);
  for (std::size_t i = 0; i < n; ++i) {
    const double w = curve.weights[i];
    base[i * components + 0] = w * (curve.poles[2 * i] - mu.centre());
    base[i * components + 1] = w * (curve.poles[2 * i + 1] - mv.centre());
    base[i * components + 2] = w;
  }
  const std::vector<double> flat = curve.knots.flat();
  const auto qq = static_cast<std::size_t>(q);
  const std::size_t product_degree = 2 * qq;
  std::vector<Piece> pieces;
  std::vector<double> args(qq);
  std::vector<double> qu(qq + 1), qv(qq + 1), pu(qq + 1), pv(qq + 1);
  for (std::size_t s = 0; s + 1 < breaks.size(); ++s) {
    const double a = breaks[s], b = breaks[s + 1];
    const std::size_t span = detail::find_span(flat, q, n, 0.5 * (a + b));
    for (std::size_t r = 0; r <= qq; ++r) {
      std::fill(args.begin(), args.end(), a);
      std::fill(args.begin() + static_cast<std::ptrdiff_t>(qq - r), args.end(), b);
      double point[components];
      detail::blossom(flat, q, span, base, components, args, point);
      pu[r] = point[0];
      pv[r] = point[1];
      qu[r] = point[2] + mu.kappa() * point[0];
      qv[r] = point[2] + mv.kappa() * point[1];
      if (!(qu[r] > 0.0) || !(qv[r] > 0.0) || !std::isfinite(qu[r]) || !std::isfinite(qv[r]))
        return fail(Errc::pole_in_domain, "a map's pole may be met by the pcurve");
    }
    Piece piece{a, b, std::vector<double>((product_degree + 1) * components, 0.0)};
    for (std::size_t i = 0; i <= qq; ++i)
      for (std::size_t j = 0; j <= qq; ++j) {
        const double f = binomial(q, int(i)) * binomial(q, int(j)) / binomial(2 * q, int(i + j));
        double* c = piece.coeffs.data() + (i + j) * components;
        c[0] += f * pu[i] * qv[j];
        c[1] += f * pv[i] * qu[j];
        c[2] += f * qu[i] * qv[j];
      }
    pieces.push_back(std::move(piece));
  }

  std::vector<int> mults{2 * q + 1};
  for (int m : interior_mults) mults.push_back(q + m);
  mults.push_back(2 * q + 1);
  std::vector<double> out_flat;
  std::vector<double> coeffs = coefficients(pieces, breaks, mults, 2 * q, out_flat);
  const auto bad_weight = [&] {
    for (std::size_t i = 0; i < coeffs.size(); i += components)
      if (!(coeffs[i + 2] > 0.0) || !std::isfinite(coeffs[i + 2])) return true;
    return false;
  };
  if (bad_weight()) {
    for (std::size_t k = 1; k + 1 < mults.size(); ++k) mults[k] = 2 * q;
    coeffs = coefficients(pieces, breaks, mults, 2 * q, out_flat);
    if (bad_weight()) return fail(Errc::pole_in_domain, "the image has non-positive weights");
  }

  Nurbs out;
  out.dim = 2;
  out.knots = KnotVector{2 * q, breaks, mults};
  const std::size_t count = coeffs.size() / components;
  double w_max = 0.0;
  for (std::size_t i = 0; i < count; ++i) w_max = std::max(w_max, coeffs[i * components + 2]);
  out.poles.resize(2 * count);
  out.weights.resize(count);
  for (std::size_t i = 0; i < count; ++i) {
    const double w = coeffs[i * components + 2];
    out.poles[2 * i] = mu.centre_image() + mu.slope() * coeffs[i * components] / w;
    out.poles[2 * i + 1] = mv.centre_image() + mv.slope() * coeffs[i * components + 1] / w;
    out.weights[i] = w / w_max;
  }
  return out;
}

}  // namespace knotmark
