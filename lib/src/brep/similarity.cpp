// Horn's closed-form absolute orientation with scale. The 4×4 symmetric eigenproblem is solved by
// OCCT's math_Jacobi (already linked), so no further linear-algebra dependency is needed.
#include "brep/similarity.h"

#include <math_Jacobi.hxx>
#include <math_Matrix.hxx>
#include <math_Vector.hxx>

#include <algorithm>
#include <cmath>

namespace knotmark::brep {
namespace {

/// A point set whose second principal extent is below this fraction of its first is treated as a
/// line: its rotation about that line is not determined by the points.
constexpr double collinear_ratio = 1e-6;

Point3 centroid(std::span<const Point3> p) {
  Point3 c{};
  for (const Point3& x : p)
    for (int k = 0; k < 3; ++k) c[std::size_t(k)] += x[std::size_t(k)];
  for (double& v : c) v /= double(p.size());
  return c;
}

}  // namespace

Point3 Similarity::apply(const Point3& x) const {
  Point3 y{};
  for (std::size_t r = 0; r < 3; ++r)
    y[r] = scale * (rotation[r][0] * x[0] + rotation[r][1] * x[1] + rotation[r][2] * x[2]) + shift[r];
  return y;
}

Similarity Similarity::inverse() const {
  Similarity inv;
  inv.scale = 1.0 / scale;
  for (std::size_t r = 0; r < 3; ++r)
    for (std::size_t c = 0; c < 3; ++c) inv.rotation[r][c] = rotation[c][r];
  const Point3 back = inv.apply(shift);
  for (std::size_t k = 0; k < 3; ++k) inv.shift[k] = -back[k];
  return inv;
}

std::optional<Similarity> fit_similarity(std::span<const Point3> from, std::span<const Point3> to) {
  if (from.size() != to.size() || from.size() < 3) return std::nullopt;
  const Point3 ca = centroid(from), cb = centroid(to);
  double s[3][3] = {};  // s[x][y] = Σ a'_x b'_y
  double norm_a = 0, norm_b = 0;
  for (std::size_t i = 0; i < from.size(); ++i) {
    Point3 a, b;
    for (std::size_t k = 0; k < 3; ++k) {
      a[k] = from[i][k] - ca[k];
      b[k] = to[i][k] - cb[k];
      norm_a += a[k] * a[k];
      norm_b += b[k] * b[k];
    }
    for (std::size_t x = 0; x < 3; ++x)
      for (std::size_t y = 0; y < 3; ++y) s[x][y] += a[x] * b[y];
  }
  if (!(norm_a > 0) || !(norm_b > 0)) return std::nullopt;
  // Degeneracy: the covariance of `from` must have a second principal value well above zero.
  math_Matrix cov(1, 3, 1, 3, 0.0);
  for (const Point3& x : from)
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) cov(r + 1, c + 1) += (x[std::size_t(r)] - ca[std::size_t(r)]) * (x[std::size_t(c)] - ca[std::size_t(c)]);
  math_Jacobi cov_eigen(cov);
  if (!cov_eigen.IsDone()) return std::nullopt;
  double e[3] = {cov_eigen.Values()(1), cov_eigen.Values()(2), cov_eigen.Values()(3)};
  std::sort(e, e + 3);
  if (!(e[1] > collinear_ratio * collinear_ratio * e[2])) return std::nullopt;

  const double sxx = s[0][0], sxy = s[0][1], sxz = s[0][2], syx = s[1][0], syy = s[1][1], syz = s[1][2],
               szx = s[2][0], szy = s[2][1], szz = s[2][2];
  math_Matrix n(1, 4, 1, 4);
  const double rows[4][4] = {{sxx + syy + szz, syz - szy, szx - sxz, sxy - syx},
                             {syz - szy, sxx - syy - szz, sxy + syx, szx + sxz},
                             {szx - sxz, sxy + syx, -sxx + syy - szz, syz + szy},
                             {sxy - syx, szx + sxz, syz + szy, -sxx - syy + szz}};
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) n(r + 1, c + 1) = rows[r][c];
  math_Jacobi eigen(n);
  if (!eigen.IsDone()) return std::nullopt;
  int best = 1;
  for (int k = 2; k <= 4; ++k)
    if (eigen.Values()(k) > eigen.Values()(best)) best = k;
  math_Vector q(1, 4);
  eigen.Vector(best, q);
  const double q0 = q(1), qx = q(2), qy = q(3), qz = q(4);
  const double qn = std::sqrt(q0 * q0 + qx * qx + qy * qy + qz * qz);
  if (!(qn > 0)) return std::nullopt;
  const double w = q0 / qn, x = qx / qn, y = qy / qn, z = qz / qn;
  Similarity t;
  t.rotation = {{{w * w + x * x - y * y - z * z, 2 * (x * y - w * z), 2 * (x * z + w * y)},
                 {2 * (y * x + w * z), w * w - x * x + y * y - z * z, 2 * (y * z - w * x)},
                 {2 * (z * x - w * y), 2 * (z * y + w * x), w * w - x * x - y * y + z * z}}};
  t.scale = std::sqrt(norm_b / norm_a);  // Horn's symmetric scale: independent of the rotation
  const Point3 moved = t.apply(ca);
  for (std::size_t k = 0; k < 3; ++k) t.shift[k] = cb[k] - moved[k];
  return t;
}

double max_deviation(const Similarity& t, std::span<const Point3> from, std::span<const Point3> to) {
  double d = 0;
  for (std::size_t i = 0; i < from.size() && i < to.size(); ++i) {
    const Point3 y = t.apply(from[i]);
    d = std::max(d, std::hypot(y[0] - to[i][0], y[1] - to[i][1], y[2] - to[i][2]));
  }
  return d;
}

}  // namespace knotmark::brep
