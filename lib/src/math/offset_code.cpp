// Offset coding, paper eq. 12: D = (Dmax − Dmin)(d + 0.5)/2^L + Dmin, with D relative to the
// direction's domain length. Reading rounds to the nearest bin centre and accepts offsets up to
// half a bin beyond either end of [Dmin, Dmax].
#include <cmath>
#include <string>

#include "knotmark/math.h"

namespace knotmark {
namespace {

/// Narrowest bin an offset can be read back from: knots written with 17 significant digits keep
/// about 1e-15 of a domain even far from 0, so this leaves a margin of 1e6 for the fit of the map.
constexpr double min_bin_width_rel = 1e-9;

Result<void> check_config(const OffsetCode& code) {
  if (code.bits < 1 || code.bits > 16)
    return fail(Errc::invalid_argument, "offset code bits must be in 1..16, got " + std::to_string(code.bits));
  if (!std::isfinite(code.min_rel) || !std::isfinite(code.max_rel) || !(code.min_rel < code.max_rel))
    return fail(Errc::invalid_argument, "offset range must be finite with min < max");
  if (!(code.bin_width() >= min_bin_width_rel))
    return fail(Errc::invalid_argument, "offset range too narrow for " + std::to_string(code.bits) +
                                            " bits: a bin would be below 1e-9 of the domain and unreadable");
  return {};
}

}  // namespace

Result<double> OffsetCode::offset(std::uint32_t symbol) const {
  if (auto ok = check_config(*this); !ok) return Unexpected(ok.error());
  if (symbol >= (1u << bits))
    return fail(Errc::invalid_argument, "symbol " + std::to_string(symbol) + " needs more than " +
                                            std::to_string(bits) + " bits");
  return (max_rel - min_rel) * (double(symbol) + 0.5) / double(1u << bits) + min_rel;
}

Result<std::uint32_t> OffsetCode::symbol(double offset_rel) const {
  if (auto ok = check_config(*this); !ok) return Unexpected(ok.error());
  const double bins = double(1u << bits);
  // Position in bins: symbol d has its centre at x = d; Dmin − w/2 is x = −1, Dmax + w/2 is x = 2^L.
  const double x = (offset_rel - min_rel) / (max_rel - min_rel) * bins - 0.5;
  if (!(x >= -1.0 && x <= bins))
    return fail(Errc::offset_out_of_range,
                "offset " + std::to_string(offset_rel) + " lies beyond half a bin outside the range");
  const double d = std::nearbyint(x);
  if (d < 0.0) return 0u;
  if (d > bins - 1.0) return static_cast<std::uint32_t>(bins - 1.0);
  return static_cast<std::uint32_t>(d);
}

}  // namespace knotmark
