// A suspect file read for extraction or verification, and the mark read from it: its slots'
// evidence and the decoded message, over the registrations of a moved symmetric part.
#include <algorithm>
#include <memory>
#include <optional>

#include "brep/model.h"
#include "brep/occt_guard.h"
#include "knotmark/brep.h"
#include "knotmark/knotmark.h"
#include "knotmark/registry.h"
#include "step/occt_reader.h"
#include "step/suspect_access.h"

namespace knotmark {

namespace fs = std::filesystem;

struct Suspect::Impl {
  step::ReadModel read;
  std::vector<Fingerprint> fingerprints;
  std::vector<StructureKey> structures;
};

Suspect::Suspect(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
Suspect::Suspect(Suspect&&) noexcept = default;
Suspect& Suspect::operator=(Suspect&&) noexcept = default;
Suspect::~Suspect() = default;
const std::vector<Fingerprint>& Suspect::fingerprints() const noexcept { return impl_->fingerprints; }
const std::vector<std::int64_t>& Suspect::structure_keys() const noexcept { return impl_->structures; }

const TopoDS_Shape& SuspectAccess::shape(const Suspect& s) { return s.impl_->read.shape; }
const step::ReadModel& SuspectAccess::read(const Suspect& s) { return s.impl_->read; }

// One read of the file, OCCT's (no hash of its bytes: nothing reads one).
Result<Suspect> Suspect::read(const fs::path& path, SuspectUse use) {
  auto read = step::read_step(path, false, use == SuspectUse::verify ? step::ReadDetail::full : step::ReadDetail::shape);
  if (!read) return Unexpected(read.error());
  return SuspectAccess::make(std::move(*read));
}

Result<Suspect> SuspectAccess::make(step::ReadModel read) {
  return occt::guarded("reading the suspect", [&]() -> Result<Suspect> {
    auto impl = std::make_unique<Suspect::Impl>();
    impl->read = std::move(read);
    const brep::StegoNets nets = brep::all_nets(impl->read.shape);
    const double size = brep::model_size(impl->read.shape);
    for (const auto& s : nets.surfaces) impl->fingerprints.push_back(brep::print_surface(*s, size).fingerprint);
    for (const auto& c : nets.curves) impl->fingerprints.push_back(brep::print_curve(*c, size).fingerprint);
    for (const auto& s : nets.surfaces) {
      const brep::RepeatedRows r = brep::repeated_rows(*s);
      impl->structures.push_back(structure_key(PrimitiveKind::surface, s->UDegree(), std::size_t(s->NbUPoles() - int(r.u)),
                                               s->VDegree(), std::size_t(s->NbVPoles() - int(r.v))));
    }
    for (const auto& c : nets.curves)
      impl->structures.push_back(structure_key(PrimitiveKind::curve, c->Degree(), std::size_t(c->NbPoles())));
    return Suspect(std::move(impl));
  });
}

namespace {

Result<std::vector<SlotEvidence>> read_slots_under(const Suspect& suspect, const Cover& cover, std::size_t choice,
                                                   std::size_t& choices) {
  auto readings = extract(cover.record, SuspectAccess::shape(suspect), cover.record.settings.offset_code(), choice, choices);
  if (!readings) return Unexpected(readings.error());
  std::vector<SlotEvidence> out;
  out.reserve(readings->size());
  for (const SlotReading& r : *readings)
    out.push_back({r.symbol, r.erasure == Erasure::none ? "" : to_string(r.erasure), r.offset_rel, r.residual});
  return out;
}

}  // namespace

Result<std::vector<SlotEvidence>> read_slots(const Suspect& suspect, const Cover& cover) {
  if (auto ok = validate(cover.record.settings); !ok) return Unexpected(ok.error());
  std::size_t choices = 1;
  return read_slots_under(suspect, cover, 0, choices);
}

Result<Extraction> extract(const Suspect& suspect, const Cover& cover, const SecretKey& key) {
  if (auto ok = validate(cover.record.settings); !ok) return Unexpected(ok.error());
  std::size_t choices = 1;
  Result<Extraction> first = fail(Errc::no_valid_mark, "no reading");
  // A moved symmetric part pairs its nets in several equally good ways; the MAC picks the right one.
  for (std::size_t choice = 0; choice < std::min(choices, brep::max_registration_choices); ++choice) {
    auto evidence = read_slots_under(suspect, cover, choice, choices);
    if (!evidence) return Unexpected(evidence.error());
    std::vector<std::optional<std::uint32_t>> symbols;
    for (const SlotEvidence& e : *evidence) symbols.push_back(e.symbol);
    auto decoded = decode(symbols, key, cover.fingerprint, cover.record.settings.codec_params());
    if (decoded) return Extraction{std::move(*decoded), std::move(*evidence)};
    if (decoded.error().code != Errc::no_valid_mark) return Unexpected(decoded.error());
    if (choice == 0) first = Unexpected(decoded.error());
  }
  return first;
}

}  // namespace knotmark
