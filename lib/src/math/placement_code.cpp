// Offset coding of placement moves, and reading a move back from a cover and a suspect frame.
// An angle may take any value on the circle at no cost, so its code spans nearly the full turn;
// slides are relative to the model size because rounding a coordinate to n digits moves it by up
// to half a unit of its n-th digit, which scales with the coordinates, not with the face.
#include <cmath>
#include <string>

#include "knotmark/placement.h"
#include "vec.h"

namespace knotmark {

using namespace detail;  // vector arithmetic on Vec3

namespace {

Result<void> check_coding(int bits, double size) {
  if (bits < 1 || bits > 16) return fail(Errc::invalid_argument, "symbol bits must be in 1..16");
  if (!(std::isfinite(size) && size > 0.0)) return fail(Errc::invalid_argument, "model size must be positive");
  return {};
}

/// The direction in which a carrier's axis slide is coded: a cone slides where it widens (its
/// radius then never reaches 0), every other carrier along +Z.
double slide_sign(const Carrier& carrier) noexcept {
  return carrier.kind == CarrierKind::cone && carrier.semi_angle < 0.0 ? -1.0 : 1.0;
}

}  // namespace

std::vector<Freedom> freedoms(CarrierKind kind) {
  switch (kind) {
    case CarrierKind::plane: return {Freedom::angle, Freedom::in_plane_x, Freedom::in_plane_y};
    case CarrierKind::cylinder:
    case CarrierKind::cone: return {Freedom::angle, Freedom::along_axis};
    case CarrierKind::sphere:
    case CarrierKind::torus:
    case CarrierKind::circle: return {Freedom::angle};
    case CarrierKind::line: return {Freedom::along_axis};
  }
  return {};
}

OffsetCode angle_code(int bits) { return {bits, 1.0 / 32.0, 31.0 / 32.0}; }
OffsetCode slide_code(int bits) { return {bits, 1.0 / 32.0, 0.5}; }

Result<PlacementMove> placement_move(const Carrier& cover, std::span<const std::uint32_t> symbols, int bits,
                                     double size) {
  if (auto ok = check_coding(bits, size); !ok) return Unexpected(ok.error());
  const std::vector<Freedom> slots = freedoms(cover.kind);
  if (symbols.size() != slots.size())
    return fail(Errc::invalid_argument, "expected " + std::to_string(slots.size()) + " symbols for this carrier");
  PlacementMove move;
  for (std::size_t i = 0; i < slots.size(); ++i) {
    const OffsetCode code = slots[i] == Freedom::angle ? angle_code(bits) : slide_code(bits);
    const auto offset = code.offset(symbols[i]);
    if (!offset) return Unexpected(offset.error());
    switch (slots[i]) {
      case Freedom::angle: move.angle = two_pi * (*offset > 0.5 ? *offset - 1.0 : *offset); break;
      case Freedom::along_axis: move.along_axis = slide_sign(cover) * *offset * size; break;
      case Freedom::in_plane_x: move.in_plane[0] = *offset * size; break;
      case Freedom::in_plane_y: move.in_plane[1] = *offset * size; break;
    }
  }
  if (auto moved = apply(cover, move); !moved) return Unexpected(moved.error());
  return move;
}

Result<MoveFit> fit_move(const Carrier& cover, const Carrier& suspect, double size) {
  if (cover.kind != suspect.kind) return fail(Errc::invalid_argument, "cover and suspect carriers differ in kind");
  if (!(std::isfinite(size) && size > 0.0)) return fail(Errc::invalid_argument, "model size must be positive");
  if (auto ok = validate(cover); !ok) return Unexpected(ok.error());
  if (auto ok = validate(suspect); !ok) return Unexpected(ok.error());
  const bool with_ref = cover.kind != CarrierKind::line;
  const Frame c = detail::orthonormal(cover.frame, with_ref), s = detail::orthonormal(suspect.frame, with_ref);
  const Vec3 d = s.location - c.location;
  MoveFit fit;
  // An axis tilted by φ has chord 2·sin(φ/2) ≈ φ; a reversed axis has chord 2.
  double residual = norm(s.axis - c.axis);
  const auto misfit = [&](double value) { residual = std::fmax(residual, std::abs(value)); };
  if (with_ref) fit.move.angle = std::atan2(dot(s.ref, c.y()), dot(s.ref, c.ref));
  const double along = dot(d, c.axis);
  const double off_axis = norm(d - along * c.axis) / size;
  switch (cover.kind) {
    case CarrierKind::plane:
      fit.move.in_plane = {dot(d, c.ref), dot(d, c.y())};
      misfit(along / size);
      break;
    case CarrierKind::cylinder:
    case CarrierKind::line:
      fit.move.along_axis = along;
      misfit(off_axis);
      misfit((suspect.radius - cover.radius) / size);
      break;
    case CarrierKind::cone:
      fit.move.along_axis = along;
      misfit(off_axis);
      // the suspect's reference circle against the cover cone at its height, normal to the surface
      misfit((suspect.radius - (cover.radius + along * std::tan(cover.semi_angle))) * std::cos(cover.semi_angle) / size);
      misfit(suspect.semi_angle - cover.semi_angle);
      break;
    case CarrierKind::sphere:
    case CarrierKind::torus:
    case CarrierKind::circle:
      misfit(norm(d) / size);
      misfit((suspect.radius - cover.radius) / size);
      misfit((suspect.minor_radius - cover.minor_radius) / size);
      break;
  }
  fit.residual = residual;
  return fit;
}

std::vector<Result<std::uint32_t>> read_symbols(const Carrier& cover, const Carrier& suspect, int bits, double size) {
  const std::vector<Freedom> slots = freedoms(cover.kind);
  std::vector<Result<std::uint32_t>> out;
  out.reserve(slots.size());
  if (auto ok = check_coding(bits, size); !ok) {
    for (std::size_t i = 0; i < slots.size(); ++i) out.emplace_back(Unexpected(ok.error()));
    return out;
  }
  const auto fit = fit_move(cover, suspect, size);
  if (!fit || !(fit->residual <= placement_fit_tolerance)) {
    const Error error = fit ? Error{Errc::not_placement_move, "suspect frame misfits a pure move by " +
                                                                  std::to_string(fit->residual)}
                            : fit.error();
    for (std::size_t i = 0; i < slots.size(); ++i) out.emplace_back(Unexpected(error));
    return out;
  }
  for (const Freedom slot : slots) {
    switch (slot) {
      case Freedom::angle: {
        const double turns = fit->move.angle / two_pi;
        out.push_back(angle_code(bits).symbol(turns < 0.0 ? turns + 1.0 : turns));
        break;
      }
      case Freedom::along_axis:
        out.push_back(slide_code(bits).symbol(slide_sign(cover) * fit->move.along_axis / size));
        break;
      case Freedom::in_plane_x: out.push_back(slide_code(bits).symbol(fit->move.in_plane[0] / size)); break;
      case Freedom::in_plane_y: out.push_back(slide_code(bits).symbol(fit->move.in_plane[1] / size)); break;
    }
  }
  return out;
}

}  // namespace knotmark
