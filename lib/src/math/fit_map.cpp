// Reading a map back (the inverse of paper eq. 9 and section 2.3's offset D = s_2 − u_2).
//
// Hand-written: no Debian-packaged library fits Möbius maps, and the problem is tiny.
// Model, in the cover's normalised parameter t = (u − lo)/L (L the cover's domain length):
//   stego knots   σ_i = A·φ_k(t_i) + B,  φ_k(t) = (1 + k)·t / (1 + k·t),
//   weight ratios log r_i = c − Σ_{j=1..p} log(1 + k·t_{i+j})          (eq. 9),
// where σ are the stego knots normalised by the stego's own domain ends, (A, B) absorb any affine
// renormalisation of the stego knot range (affine post-composition does not change a Möbius map's
// denominator, so the weights still see the same pole), and c absorbs the common weight factor.
// φ_k is the map with both domain ends fixed, so k alone carries the offset.
// Unknowns (k, A, B, c): a linear estimate of k first (each knot gives k·t(σ − 1) = t − σ, each
// pair of consecutive weight ratios ρ gives k·(ρ·t_{i+p+1} − t_{i+1}) = 1 − ρ), then Gauss–Newton
// on all residuals (knots in units of the domain length, weights as log ratios).
#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <limits>
#include <string>

#include "math/bspline.h"
#include "math/least_squares.h"

namespace knotmark {
namespace {

constexpr int max_iterations = 50;
/// Gauss–Newton stops when k moves by less than a few ulps.
constexpr double step_tolerance = 8.0 * std::numeric_limits<double>::epsilon();

struct FitData {
  std::vector<double> t_knots;  // distinct cover knots, normalised
  std::vector<double> sigma;    // distinct stego knots, normalised by the stego domain
  std::vector<double> t_flat;   // flat cover knots, normalised
  std::vector<double> log_ratio;
  int degree = 1;
};

bool admissible(const FitData& data, double k) {
  // The denominator 1 + k·t must stay positive over the whole flat knot range.
  return 1.0 + k * data.t_flat.front() > 0.0 && 1.0 + k * data.t_flat.back() > 0.0;
}

double log_denominator_sum(const FitData& data, std::size_t pole, double k, double* d_dk) {
  double sum = 0.0, derivative = 0.0;
  for (int j = 1; j <= data.degree; ++j) {
    const double t = data.t_flat[pole + static_cast<std::size_t>(j)];
    sum += std::log1p(k * t);
    derivative += t / (1.0 + k * t);
  }
  if (d_dk != nullptr) *d_dk = derivative;
  return sum;
}

/// Residuals (and, if wanted, the Jacobian row-major, 4 columns) at θ = (k, A, B, c).
std::vector<double> residuals(const FitData& data, const std::array<double, 4>& theta,
                              std::vector<double>* jacobian) {
  const auto [k, a, b, c] = theta;
  const std::size_t knots = data.t_knots.size();
  const std::size_t poles = data.log_ratio.size();
  std::vector<double> e(knots + poles);
  if (jacobian != nullptr) jacobian->assign(4 * (knots + poles), 0.0);
  for (std::size_t i = 0; i < knots; ++i) {
    const double t = data.t_knots[i];
    const double m = 1.0 + k * t;
    const double phi = (1.0 + k) * t / m;
    e[i] = a * phi + b - data.sigma[i];
    if (jacobian != nullptr) {
      double* row = jacobian->data() + 4 * i;
      row[0] = a * t * (1.0 - t) / (m * m);
      row[1] = phi;
      row[2] = 1.0;
    }
  }
  for (std::size_t i = 0; i < poles; ++i) {
    double d_dk = 0.0;
    e[knots + i] = c - log_denominator_sum(data, i, k, &d_dk) - data.log_ratio[i];
    if (jacobian != nullptr) {
      double* row = jacobian->data() + 4 * (knots + i);
      row[0] = -d_dk;
      row[3] = 1.0;
    }
  }
  return e;
}

double rms(const std::vector<double>& e) {
  double sum = 0.0;
  for (double x : e) sum += x * x;
  return std::sqrt(sum / double(e.size()));
}

double initial_k(const FitData& data) {
  double num = 0.0, den = 0.0;
  for (std::size_t i = 0; i < data.t_knots.size(); ++i) {
    const double t = data.t_knots[i], s = data.sigma[i];
    const double a = t * (s - 1.0), b = t - s;
    num += a * b;
    den += a * a;
  }
  const auto p = static_cast<std::size_t>(data.degree);
  for (std::size_t i = 0; i + 1 < data.log_ratio.size(); ++i) {
    const double rho = std::exp(data.log_ratio[i + 1] - data.log_ratio[i]);
    const double a = rho * data.t_flat[i + p + 1] - data.t_flat[i + 1], b = 1.0 - rho;
    num += a * b;
    den += a * a;
  }
  const double k = den > 0.0 ? num / den : 0.0;
  return std::isfinite(k) && admissible(data, k) ? k : 0.0;
}

}  // namespace

Result<MapFit> fit_map(const KnotVector& cover, const KnotVector& stego,
                       std::span<const double> weight_ratios, double tolerance) {
  if (auto ok = validate(cover); !ok) return Unexpected(ok.error());
  if (auto ok = validate(stego); !ok) return Unexpected(ok.error());
  if (cover.degree != stego.degree || cover.knots.size() != stego.knots.size() || cover.mults != stego.mults)
    return fail(Errc::invalid_argument, "cover and stego directions differ in degree or knot structure");
  const std::size_t n = cover.pole_count();
  if (weight_ratios.size() != n)
    return fail(Errc::invalid_argument, "one weight ratio per pole expected");
  for (double r : weight_ratios)
    if (!(r > 0.0) || !std::isfinite(r)) return fail(Errc::invalid_argument, "weight ratios must be positive");

  const Interval dom = cover.domain();
  const Interval stego_dom = stego.domain();
  const double length = dom.length();
  FitData data;
  data.degree = cover.degree;
  for (std::size_t i = 0; i < cover.knots.size(); ++i) {
    data.t_knots.push_back((cover.knots[i] - dom.lo) / length);
    data.sigma.push_back((stego.knots[i] - stego_dom.lo) / stego_dom.length());
  }
  for (double u : cover.flat()) data.t_flat.push_back((u - dom.lo) / length);
  double mean = 0.0;
  for (double r : weight_ratios) mean += std::log(r);
  mean /= double(n);
  for (double r : weight_ratios) data.log_ratio.push_back(std::log(r) - mean);

  const double k0 = initial_k(data);
  double c0 = 0.0;
  for (std::size_t i = 0; i < n; ++i) c0 += log_denominator_sum(data, i, k0, nullptr) + data.log_ratio[i];
  std::array<double, 4> theta{k0, 1.0, 0.0, c0 / double(n)};

  std::vector<double> jacobian;
  std::vector<double> e = residuals(data, theta, &jacobian);
  for (int iteration = 0; iteration < max_iterations; ++iteration) {
    std::vector<double> rhs(e.size());
    for (std::size_t i = 0; i < e.size(); ++i) rhs[i] = -e[i];
    auto step = detail::least_squares(jacobian, e.size(), 4, rhs);
    if (!step) return fail(Errc::invalid_argument, "the direction carries no readable map");
    // Halve steps that would put the pole into the knot range or increase the misfit.
    double factor = 1.0;
    std::array<double, 4> next{};
    std::vector<double> next_e;
    bool accepted = false;
    for (int halving = 0; halving < 40; ++halving, factor *= 0.5) {
      for (std::size_t j = 0; j < 4; ++j) next[j] = theta[j] + factor * (*step)[j];
      if (!admissible(data, next[0])) continue;
      next_e = residuals(data, next, nullptr);
      if (rms(next_e) <= rms(e) * (1.0 + 1e-12) + std::numeric_limits<double>::min()) {
        accepted = true;
        break;
      }
    }
    if (!accepted) break;
    const double dk = std::abs(next[0] - theta[0]);
    theta = next;
    e = residuals(data, theta, &jacobian);
    if (dk <= step_tolerance * (1.0 + std::abs(theta[0]))) break;
  }

  const double residual = rms(e);
  const double k = theta[0];
  const double a = theta[1];
  if (!std::isfinite(residual) || !(residual <= tolerance))
    return fail(Errc::not_mobius_image,
                "no Möbius map explains the stego direction (residual " + std::to_string(residual) + ")");
  if (!(a > 0.0) || !admissible(data, k))
    return fail(Errc::not_mobius_image, "the fitted map is not increasing on the knot range");

  MapFit fit;
  fit.map = k == 0.0 ? MobiusMap() : MobiusMap::centred(dom.lo, dom.lo, 1.0 + k, k / length);
  const double t_ref = (reference_parameter(cover) - dom.lo) / length;
  fit.offset_rel = k * t_ref * (1.0 - t_ref) / (1.0 + k * t_ref);
  fit.residual = residual;
  return fit;
}

}  // namespace knotmark

namespace knotmark {

int carried_digits(std::span<const double> values) {
  int most = 1;
  char text[64];
  for (double x : values) {
    if (!std::isfinite(x) || x == 0.0) continue;
    // Shortest round-trip form (std::to_chars): its mantissa digits are what the value carries.
    const auto r = std::to_chars(text, text + sizeof text, x, std::chars_format::scientific);
    int digits = 0;
    for (const char* c = text; c != r.ptr && *c != 'e'; ++c) digits += (*c >= '0' && *c <= '9');
    most = std::max(most, digits);
  }
  return std::min(most, 17);
}

double fit_tolerance(const KnotVector& stego, std::span<const double> stego_weights, int digits) {
  // Half a unit in the last of `digits` significant digits of x.
  auto half_ulp = [digits](double x) {
    return x == 0.0 ? 0.0 : 0.5 * std::pow(10.0, std::floor(std::log10(std::abs(x))) - double(digits - 1));
  };
  const double length = stego.domain().length();
  double noise = 0.0;
  if (length > 0)
    for (double u : stego.knots) noise = std::max(noise, half_ulp(u) / length);
  for (double w : stego_weights)
    if (w > 0) noise = std::max(noise, half_ulp(w) / w);  // d log w = dw / w
  // A least-squares residual is at most the data's error, and a Möbius fit of knots and weights
  // propagates each error with a factor near one: twice the largest error is a safe bound.
  return std::max(default_fit_tolerance, 2.0 * noise);
}

}  // namespace knotmark
