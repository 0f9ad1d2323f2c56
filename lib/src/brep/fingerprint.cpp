// Control-net fingerprints: quantized poles, canonical over the net's symmetries, BLAKE2b.
#include <sodium.h>

#include <algorithm>
#include <cmath>
#include <cstdint>

#include "brep/model.h"

namespace knotmark::brep {
namespace {

/// Poles are quantized to this fraction of the model size before hashing: far above the 1e-12
/// relative noise of a 12-digit re-export and of unit scaling, far below any design change.
constexpr double fingerprint_quantum_rel = 1e-9;

struct Dims {
  int n1 = 1, n2 = 1;
};

Dims forward_dims(Dims d, const Symmetry& s) { return s.swap ? Dims{d.n2, d.n1} : d; }

/// Index (i, j) of a net of dims d, seen under s (0-based), in the transformed net.
std::pair<int, int> forward(int i, int j, Dims d, const Symmetry& s) {
  if (s.swap) { std::swap(i, j); std::swap(d.n1, d.n2); }
  if (s.reverse_u) i = d.n1 - 1 - i;
  if (s.reverse_v) j = d.n2 - 1 - j;
  return {i, j};
}

/// The inverse of forward: index (a, b) of the transformed net (dims m) in the original net.
std::pair<int, int> backward(int a, int b, Dims m, const Symmetry& s) {
  if (s.reverse_v) b = m.n2 - 1 - b;
  if (s.reverse_u) a = m.n1 - 1 - a;
  if (s.swap) std::swap(a, b);
  return {a, b};
}

bool last_row_repeats(const Geom_BSplineSurface& s, bool along_u) {
  const int n = along_u ? s.NbVPoles() : s.NbUPoles();
  const int last = along_u ? s.NbUPoles() : s.NbVPoles();
  if (last < 3) return false;
  for (int k = 1; k <= n; ++k) {
    const gp_Pnt& a = along_u ? s.Pole(1, k) : s.Pole(k, 1);
    const gp_Pnt& b = along_u ? s.Pole(last, k) : s.Pole(k, last);
    if (a.Distance(b) > closure_tolerance) return false;
  }
  return true;
}

std::int64_t quantize(double x, double quantum) {
  return static_cast<std::int64_t>(std::llround(x / quantum));
}

struct Net {
  Dims dims;
  int deg1 = 0, deg2 = 0;
  int kind = 0;
  std::vector<std::array<double, 3>> poles;  // row-major: index i * n2 + j
  const std::array<double, 3>& at(int i, int j) const { return poles[std::size_t(i) * std::size_t(dims.n2) + std::size_t(j)]; }
};

Net net_of(const Geom_BSplineSurface& s) {
  Net n;
  n.kind = 0;
  const PoleCounts counts = distinct_pole_counts(s);
  n.dims = {int(counts.u), int(counts.v)};
  n.deg1 = s.UDegree();
  n.deg2 = s.VDegree();
  n.poles.reserve(std::size_t(n.dims.n1) * std::size_t(n.dims.n2));
  for (int i = 1; i <= n.dims.n1; ++i)
    for (int j = 1; j <= n.dims.n2; ++j) {
      const gp_Pnt& p = s.Pole(i, j);
      n.poles.push_back({p.X(), p.Y(), p.Z()});
    }
  return n;
}

Net net_of(const Geom_BSplineCurve& c) {
  Net n;
  n.kind = 1;
  n.dims = {c.NbPoles(), 1};
  n.deg1 = c.Degree();
  for (int i = 1; i <= c.NbPoles(); ++i) {
    const gp_Pnt& p = c.Pole(i);
    n.poles.push_back({p.X(), p.Y(), p.Z()});
  }
  return n;
}

unsigned symmetry_count(const Net& n) { return n.kind == 0 ? 8u : 2u; }
Symmetry symmetry(const Net& n, unsigned k) {
  // A curve has one symmetry besides the identity: reversal (bit 1 of the recorded orientation).
  return n.kind == 0 ? Symmetry::from_bits(k) : Symmetry::from_bits(k == 0 ? 0u : 2u);
}
std::uint8_t orientation_bits(const Net& n, unsigned k) { return std::uint8_t(n.kind == 0 ? k : (k == 0 ? 0 : 2)); }

std::vector<std::int64_t> serialize(const Net& n, const Symmetry& s, double quantum) {
  const Dims m = forward_dims(n.dims, s);
  const int d1 = s.swap ? n.deg2 : n.deg1;
  const int d2 = s.swap ? n.deg1 : n.deg2;
  std::vector<std::int64_t> out{n.kind, d1, d2, m.n1, m.n2};
  out.reserve(out.size() + 3 * n.poles.size());
  for (int a = 0; a < m.n1; ++a)
    for (int b = 0; b < m.n2; ++b) {
      auto [i, j] = backward(a, b, m, s);
      for (double x : n.at(i, j)) out.push_back(quantize(x, quantum));
    }
  return out;
}

std::vector<std::array<double, 3>> samples(const Net& n, const Symmetry& s) {
  const Dims m = forward_dims(n.dims, s);
  std::vector<std::pair<int, int>> where;
  if (n.kind == 0) {
    where = {{0, 0}, {m.n1 - 1, 0}, {0, m.n2 - 1}, {m.n1 - 1, m.n2 - 1},
             {m.n1 / 2, 0}, {m.n1 / 2, m.n2 - 1}, {0, m.n2 / 2}, {m.n1 - 1, m.n2 / 2}};
  } else {
    for (int k = 0; k < 8; ++k) where.push_back({k * (m.n1 - 1) / 7, 0});
  }
  std::vector<std::array<double, 3>> out;
  for (auto [a, b] : where) {
    auto [i, j] = backward(a, b, m, s);
    out.push_back(n.at(i, j));
  }
  return out;
}

NetPrint print(const Net& n, double model_size) {
  const double quantum = model_size > 0 ? model_size * fingerprint_quantum_rel : fingerprint_quantum_rel;
  NetPrint out;
  std::vector<std::int64_t> best;
  for (unsigned k = 0; k < symmetry_count(n); ++k) {
    std::vector<std::int64_t> ser = serialize(n, symmetry(n, k), quantum);
    if (best.empty() || ser < best) {
      best = std::move(ser);
      out.orientations = {orientation_bits(n, k)};
    } else if (ser == best) {
      out.orientations.push_back(orientation_bits(n, k));
    }
  }
  // BLAKE2b (libsodium, already a dependency): a 32-byte name for the canonical net; collision
  // resistance is not needed for security here, but it makes accidental clashes negligible.
  crypto_generichash(out.fingerprint.data(), out.fingerprint.size(),
                     reinterpret_cast<const unsigned char*>(best.data()), best.size() * sizeof(std::int64_t),
                     nullptr, 0);
  out.samples = samples(n, Symmetry::from_bits(out.orientations.front()));
  return out;
}

}  // namespace

RepeatedRows repeated_rows(const Geom_BSplineSurface& s) {
  return {!s.IsUPeriodic() && last_row_repeats(s, true), !s.IsVPeriodic() && last_row_repeats(s, false)};
}

PoleCounts distinct_pole_counts(const Geom_BSplineSurface& s) {
  const RepeatedRows r = repeated_rows(s);
  return {std::size_t(s.NbUPoles() - int(r.u)), std::size_t(s.NbVPoles() - int(r.v))};
}

PoleCounts distinct_pole_counts(const PrimitiveRecord& r) {
  return {r.u.pole_count() - std::size_t(r.repeated_u), r.v.pole_count() - std::size_t(r.repeated_v)};
}

WeightGrid without_repeated(const WeightGrid& g, RepeatedRows r) {
  WeightGrid out;
  out.rows = g.rows - std::size_t(r.u);
  out.cols = g.cols - std::size_t(r.v);
  for (std::size_t i = 0; i < out.rows; ++i)
    for (std::size_t j = 0; j < out.cols; ++j) out.w.push_back(g.w[i * g.cols + j]);
  return out;
}

NetPrint print_surface(const Geom_BSplineSurface& s, double size) { return print(net_of(s), size); }
NetPrint print_curve(const Geom_BSplineCurve& c, double size) { return print(net_of(c), size); }

std::vector<std::array<double, 3>> samples_under(const Geom_BSplineSurface& s, unsigned bits) {
  return samples(net_of(s), Symmetry::from_bits(bits));
}
std::vector<std::array<double, 3>> samples_under(const Geom_BSplineCurve& c, unsigned bits) {
  return samples(net_of(c), Symmetry::from_bits(bits));
}

DirectionMatch match_direction(PrimitiveKind kind, std::uint8_t cover_orientation, std::uint8_t stego_orientation,
                               Direction cover_dir) {
  if (kind == PrimitiveKind::curve)
    return {Direction::u, bool((cover_orientation ^ stego_orientation) & 2u)};
  // Follow two neighbouring poles of a generic net through cover → canonical → stego.
  const Symmetry tc = Symmetry::from_bits(cover_orientation), ts = Symmetry::from_bits(stego_orientation);
  const Dims cover{5, 7};
  const Dims canonical = forward_dims(cover, tc);
  auto to_stego = [&](int i, int j) {
    auto [a, b] = forward(i, j, cover, tc);
    return backward(a, b, canonical, ts);
  };
  auto p0 = to_stego(2, 3);
  auto p1 = cover_dir == Direction::u ? to_stego(3, 3) : to_stego(2, 4);
  if (p1.first != p0.first) return {Direction::u, p1.first < p0.first};
  return {Direction::v, p1.second < p0.second};
}

WeightGrid weights_in_cover_layout(const WeightGrid& stego, PrimitiveKind kind, std::uint8_t cover_orientation,
                                   std::uint8_t stego_orientation) {
  const Symmetry tc = kind == PrimitiveKind::curve ? Symmetry::from_bits(cover_orientation & 2u)
                                                   : Symmetry::from_bits(cover_orientation);
  const Symmetry ts = kind == PrimitiveKind::curve ? Symmetry::from_bits(stego_orientation & 2u)
                                                   : Symmetry::from_bits(stego_orientation);
  const Dims sd{int(stego.rows), int(stego.cols)};
  const Dims canonical = forward_dims(sd, ts);
  const Dims cover = forward_dims(canonical, tc);  // a swap is its own inverse on dims
  WeightGrid out;
  out.rows = std::size_t(cover.n1);
  out.cols = std::size_t(cover.n2);
  out.w.resize(out.rows * out.cols);
  for (int i = 0; i < cover.n1; ++i)
    for (int j = 0; j < cover.n2; ++j) {
      auto [a, b] = forward(i, j, cover, tc);
      auto [si, sj] = backward(a, b, canonical, ts);
      out.w[std::size_t(i) * out.cols + std::size_t(j)] = stego.w[std::size_t(si) * stego.cols + std::size_t(sj)];
    }
  return out;
}

KnotVector reversed(const KnotVector& k) {
  KnotVector out;
  out.degree = k.degree;
  out.knots.assign(k.knots.rbegin(), k.knots.rend());
  for (double& x : out.knots) x = -x;
  out.mults.assign(k.mults.rbegin(), k.mults.rend());
  return out;
}

}  // namespace knotmark::brep
