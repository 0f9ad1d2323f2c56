// Extraction: match, read every slot's map, decode its symbol or name the erasure.
#include <cmath>
#include <limits>

#include "brep/model.h"
#include "brep/occt_guard.h"

namespace knotmark {
namespace {

/// An offset this far below Dmin (in units of Dmin) reads as "unchanged" rather than "out of
/// range": an unmarked direction fits g = identity up to rounding.
constexpr double unchanged_fraction = 0.5;

}  // namespace

const char* to_string(Erasure reason) noexcept {
  switch (reason) {
    case Erasure::none: return "none";
    case Erasure::missing: return "missing";
    case Erasure::unmatched: return "unmatched";
    case Erasure::unchanged: return "unchanged";
    case Erasure::offset_out_of_range: return "offset out of range";
    case Erasure::not_mobius_image: return "not a Möbius image";
  }
  return "?";
}

Result<std::vector<SlotReading>> extract(const CoverRecord& record, const TopoDS_Shape& stego, const OffsetCode& code) {
  std::size_t choices = 1;
  return extract(record, stego, code, 0, choices);
}

Result<std::vector<SlotReading>> extract(const CoverRecord& record, const TopoDS_Shape& stego, const OffsetCode& code,
                                         std::size_t choice, std::size_t& choices) {
  return occt::guarded("extract", [&]() -> Result<std::vector<SlotReading>> {
    if (stego.IsNull()) return fail(Errc::invalid_argument, "extract: null stego shape");
    const brep::StegoNets nets = brep::all_nets(stego);
    const auto matches = brep::match(record, nets, choice, &choices);
    std::vector<SlotReading> out;
    out.reserve(record.slots.size());
    for (const SlotRecord& slot : record.slots) {
      SlotReading reading;
      const auto& m = matches[slot.primitive];
      if (!m) {
        reading.erasure = Erasure::missing;
        out.push_back(reading);
        continue;
      }
      const PrimitiveRecord& pr = record.primitives[slot.primitive];
      // A symmetric net matches in several orientations, and each fits some map: prefer a reading
      // that decodes, then the orientation the cover had, then the smallest residual.
      std::optional<brep::DirectionReading> best;
      int best_rank = 0;
      Errc last_error = Errc::invalid_argument;
      for (std::uint8_t o : m->stego_orientations) {
        auto r = brep::read_direction(pr, slot_direction(slot), nets, m->stego_index, o, code);
        if (!r) { last_error = r.error().code; continue; }
        const int rank = (code.symbol(r->fit.offset_rel) ? 2 : 0) + (o == pr.orientation ? 1 : 0);
        if (!best || rank > best_rank || (rank == best_rank && r->fit.residual < best->fit.residual)) {
          best = *r;
          best_rank = rank;
        }
      }
      if (!best) {
        reading.erasure = last_error == Errc::not_mobius_image ? Erasure::not_mobius_image : Erasure::unmatched;
        out.push_back(reading);
        continue;
      }
      reading.offset_rel = best->fit.offset_rel;
      reading.residual = best->fit.residual;
      if (std::abs(reading.offset_rel) < unchanged_fraction * code.min_rel) {
        reading.erasure = Erasure::unchanged;
      } else if (auto s = code.symbol(reading.offset_rel)) {
        reading.symbol = *s;
      } else {
        reading.erasure = Erasure::offset_out_of_range;
      }
      out.push_back(reading);
    }
    return out;
  });
}

Result<std::vector<SlotReading>> extract(const TopoDS_Shape& cover, const TopoDS_Shape& stego, const OffsetCode& code) {
  auto record = make_record(cover, code);
  if (!record) return fail(record.error().code, record.error().message);
  return extract(*record, stego, code);
}

}  // namespace knotmark
