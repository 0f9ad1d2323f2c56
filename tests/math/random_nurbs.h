#pragma once
// Seeded random B-splines for the math tests, and a tensor-product surface evaluator.
// The seed is printed and may be overridden with the environment variable KNOTMARK_SEED.

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <iostream>
#include <random>
#include <string>
#include <vector>

#include "knotmark/math.h"
#include "support/seed.h"

namespace knotmark::testing {

/// The seed for a test: KNOTMARK_SEED if set, else `fallback`; printed so a failure can be rerun.
inline std::uint64_t test_seed(std::uint64_t fallback) {
  const std::uint64_t seed = test_support::seed_or_environment(fallback);
  std::cout << "[ seed     ] KNOTMARK_SEED=" << seed << '\n';
  return seed;
}

using Rng = std::mt19937_64;

inline double uniform(Rng& rng, double lo, double hi) {
  return std::uniform_real_distribution<double>(lo, hi)(rng);
}
inline int uniform_int(Rng& rng, int lo, int hi) { return std::uniform_int_distribution<int>(lo, hi)(rng); }

/// Knot ranges met in real files (DESIGN: "[-15.8, -13.7], arc length in metres, [0,1]").
inline Interval random_range(Rng& rng) {
  static const Interval ranges[] = {{0.0, 1.0}, {-15.8, -13.7}, {131.0, 135.0}, {-0.02, 0.035}, {2.5, 40.0}};
  return ranges[uniform_int(rng, 0, 4)];
}

/// A random knot vector on `range`: `spans` interior spans of comparable length (0.4..1 of each
/// other, so that curve speeds stay bounded), interior multiplicities 1..max_mult, clamped ends or,
/// if `clamped` is false, random mults 1..p+1 at the ends with p external knots beyond each end.
inline KnotVector random_knots(Rng& rng, int degree, Interval range, int spans, int max_mult, bool clamped = true) {
  KnotVector kv;
  kv.degree = degree;
  std::vector<double> lengths(static_cast<std::size_t>(spans));
  double total = 0.0;
  for (double& l : lengths) total += (l = uniform(rng, 0.4, 1.0));
  const double h = range.length() / total;
  if (clamped) {
    kv.knots.push_back(range.lo);
    kv.mults.push_back(degree + 1);
  }
  double u = range.lo;
  if (!clamped) {
    // External knots below the domain, then the domain start with a random multiplicity.
    const int m0 = uniform_int(rng, 1, degree);
    const int ext = degree + 1 - m0;
    std::vector<double> below;
    double x = range.lo;
    for (int e = 0; e < ext; ++e) below.push_back(x -= h * uniform(rng, 0.4, 1.0));
    for (auto it = below.rbegin(); it != below.rend(); ++it) {
      kv.knots.push_back(*it);
      kv.mults.push_back(1);
    }
    kv.knots.push_back(range.lo);
    kv.mults.push_back(m0);
  }
  for (int s = 0; s + 1 < spans; ++s) {
    u += h * lengths[static_cast<std::size_t>(s)];
    kv.knots.push_back(u);
    kv.mults.push_back(uniform_int(rng, 1, std::max(1, max_mult)));
  }
  if (clamped) {
    kv.knots.push_back(range.hi);
    kv.mults.push_back(degree + 1);
  } else {
    const int m1 = uniform_int(rng, 1, degree);
    kv.knots.push_back(range.hi);
    kv.mults.push_back(m1);
    double x = range.hi;
    for (int e = 0; e < degree + 1 - m1; ++e) {
      kv.knots.push_back(x += h * uniform(rng, 0.4, 1.0));
      kv.mults.push_back(1);
    }
  }
  return kv;
}

/// A random curve: poles in a box of size ~`size` around `centre`, weights in [0.5, 2] (or 1).
inline Nurbs random_curve(Rng& rng, const KnotVector& kv, int dim, bool rational, double size = 1.0,
                          double centre = 0.0) {
  Nurbs c;
  c.knots = kv;
  c.dim = dim;
  const std::size_t n = kv.pole_count();
  for (std::size_t i = 0; i < n * static_cast<std::size_t>(dim); ++i)
    c.poles.push_back(centre + size * uniform(rng, -0.5, 0.5));
  for (std::size_t i = 0; i < n; ++i) c.weights.push_back(rational ? uniform(rng, 0.5, 2.0) : 1.0);
  return c;
}

/// Diagonal of the bounding box of the poles (the control net's size).
inline double net_size(const std::vector<double>& poles, int dim) {
  double sum = 0.0;
  for (int c = 0; c < dim; ++c) {
    double lo = INFINITY, hi = -INFINITY;
    for (std::size_t i = static_cast<std::size_t>(c); i < poles.size(); i += static_cast<std::size_t>(dim)) {
      lo = std::min(lo, poles[i]);
      hi = std::max(hi, poles[i]);
    }
    sum += (hi - lo) * (hi - lo);
  }
  return std::sqrt(sum);
}

inline double distance(const std::vector<double>& a, const std::vector<double>& b) {
  double sum = 0.0;
  for (std::size_t i = 0; i < a.size(); ++i) sum += (a[i] - b[i]) * (a[i] - b[i]);
  return std::sqrt(sum);
}

/// A tensor-product rational surface: poles row-major (i along u, j along v), dim each.
struct Surface {
  KnotVector u, v;
  int dim = 3;
  std::vector<double> poles;
  WeightGrid weights;
};

/// S(u, v) by curve evaluation: each row's homogeneous poles are a non-rational curve in v, whose
/// values are the homogeneous poles of a non-rational curve in u.
inline std::vector<double> evaluate_surface(const Surface& s, double u, double v) {
  const std::size_t rows = s.weights.rows, cols = s.weights.cols;
  const auto dim = static_cast<std::size_t>(s.dim);
  Nurbs along_u;
  along_u.knots = s.u;
  along_u.dim = s.dim + 1;
  along_u.weights.assign(rows, 1.0);
  for (std::size_t i = 0; i < rows; ++i) {
    Nurbs row;
    row.knots = s.v;
    row.dim = s.dim + 1;
    row.weights.assign(cols, 1.0);
    for (std::size_t j = 0; j < cols; ++j) {
      const double w = s.weights.w[i * cols + j];
      for (std::size_t c = 0; c < dim; ++c) row.poles.push_back(w * s.poles[(i * cols + j) * dim + c]);
      row.poles.push_back(w);
    }
    const std::vector<double> h = evaluate(row, v);
    along_u.poles.insert(along_u.poles.end(), h.begin(), h.end());
  }
  const std::vector<double> h = evaluate(along_u, u);
  std::vector<double> point(dim);
  for (std::size_t c = 0; c < dim; ++c) point[c] = h[c] / h[dim];
  return point;
}

}  // namespace knotmark::testing
