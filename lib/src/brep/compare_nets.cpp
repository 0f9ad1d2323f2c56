// Verify's net comparison (compare_nets.h): the matcher's pairs, then the nets it left out as
// ties, in another periodic form or as further assembly instances, paired by their sample poles.
#include "brep/compare_nets.h"

#include <Geom_BSplineCurve.hxx>
#include <Geom_BSplineSurface.hxx>
#include <Standard_Failure.hxx>

#include <algorithm>
#include <array>
#include <cmath>
#include <numeric>
#include <set>

#include "brep/face_print.h"

namespace knotmark::brep {

CoverRecord with_unmarked_nets(const CoverRecord& record) {
  CoverRecord all = record;
  for (const NetRecord& n : record.unmarked_nets) {
    PrimitiveRecord p;
    p.fingerprint = n.fingerprint;
    p.kind = n.kind;
    // Only degree and pole count matter to the matcher: {0, 1} with end multiplicities that sum to them.
    auto direction = [](std::uint32_t degree, std::uint32_t poles) {
      return KnotVector{int(degree), {0.0, 1.0}, {int(degree) + 1, int(poles)}};
    };
    p.u = direction(n.structure[0], n.structure[1]);
    if (n.kind == PrimitiveKind::surface) p.v = direction(n.structure[2], n.structure[3]);
    p.sample_poles = n.sample_poles;
    p.anchor = n.anchor;
    all.primitives.push_back(std::move(p));
  }
  return all;
}

namespace {

/// The orientation (symmetry bits, as brep::match gives them) under which net `i` of `nets` has the
/// structure of `r` and sample poles within `tol` of its record, seen through `to_cover`.
std::optional<std::uint8_t> samples_agree(const PrimitiveRecord& r, const brep::StegoNets& nets, std::size_t i,
                                          const brep::Similarity& to_cover, double tol) {
  if (!brep::same_structure(r, nets, i)) return std::nullopt;
  const bool surface = i < nets.surfaces.size();
  for (unsigned bits = 0; bits < (surface ? 8u : 4u); bits += surface ? 1u : 2u) {
    const std::vector<std::array<double, 3>> samples =
        surface ? brep::samples_under(*nets.surfaces[i], bits) : brep::samples_under(*nets.curves[i - nets.surfaces.size()], bits);
    if (samples.size() != r.sample_poles.size()) continue;
    bool all_near = true;
    for (std::size_t k = 0; k < samples.size() && all_near; ++k) {
      const brep::Point3 p = to_cover.apply(samples[k]);
      const auto& q = r.sample_poles[k];
      all_near = std::hypot(p[0] - q[0], p[1] - q[1], p[2] - q[2]) <= tol;
    }
    if (all_near) return std::uint8_t(bits);
  }
  return std::nullopt;
}

/// Unmarked nets that the matcher left out because two suspect nets fit them equally well (it
/// will not guess a slot's net), or because the suspect holds them in another form (called again
/// with alternative_forms): for verify either is the same geometry, so each takes the first
/// unpaired suspect net of its structure whose sample poles agree within the matcher's tolerance
/// (match.cpp's match_tolerance_rel), seen through the registration if there is one.
void pair_ambiguous_nets(const CoverRecord& all, std::size_t first, const brep::StegoNets& nets,
                         const std::optional<brep::Similarity>& registration,
                         std::vector<std::optional<brep::Match>>& matches, std::vector<bool>& paired) {
  const double size = all.model_size > 0 ? all.model_size : 1.0;
  const brep::Similarity to_cover = registration ? registration->inverse() : brep::Similarity{};
  for (std::size_t k = first; k < all.primitives.size(); ++k) {
    if (matches[k]) continue;
    for (std::size_t i = 0; i < paired.size(); ++i)
      if (!paired[i] && samples_agree(all.primitives[k], nets, i, to_cover, no_motion_rel * size)) {
        paired[i] = true;
        matches[k] = brep::Match{i, {}, false};
        break;
      }
  }
}

/// Slotted primitives that the matcher left out as a tie between twin nets (two suspect nets
/// equal within the tolerance, e.g. occt__trj6_k1-td-214 rounded: nets 1e-8 of the size apart),
/// which extraction rightly erases: verify reads every slot of such a primitive on each unpaired
/// net whose samples agree, and the first net on which all of them fit a Möbius map explains it
/// (reparameterized; its offsets are read but not decoded). A net on which some slot fits no map
/// explains nothing, so a modified twin stays missing.
void pair_twin_primitives(const CoverRecord& record, const brep::StegoNets& nets, const OffsetCode& code,
                          const std::optional<brep::Similarity>& registration,
                          std::vector<std::optional<brep::Match>>& matches, std::vector<bool>& paired,
                          std::vector<PrimitiveVerdict>& verdicts) {
  const double size = record.model_size > 0 ? record.model_size : 1.0;
  const brep::Similarity to_cover = registration ? registration->inverse() : brep::Similarity{};
  for (std::size_t k = 0; k < record.primitives.size() && k < verdicts.size(); ++k) {
    if (matches[k] || verdicts[k] != PrimitiveVerdict::missing) continue;
    for (std::size_t i = 0; i < paired.size(); ++i) {
      if (paired[i]) continue;
      const auto bits = samples_agree(record.primitives[k], nets, i, to_cover, no_motion_rel * size);
      if (!bits) continue;
      bool all_read = true;
      for (const SlotRecord& slot : record.slots)
        if (slot.primitive == k && all_read)
          all_read = bool(brep::read_direction(record.primitives[k], slot_direction(slot), nets, i, *bits, code));
      if (!all_read) continue;
      paired[i] = true;
      matches[k] = brep::Match{i, {*bits}, false};
      verdicts[k] = PrimitiveVerdict::reparameterized;
      break;
    }
  }
}

/// The unpaired nets of `nets` in the other form that the STEP reader could have given them:
/// with `periodic`, an open net that closes within `closure` made periodic (brep::closed_form for
/// surfaces; a curve whose end poles meet, as StepToGeom does for a closed curve), else a periodic
/// net made open (SetNotPeriodic). Nullopt when no net has such a form. Throws Standard_Failure.
std::optional<brep::StegoNets> alternative_forms(const brep::StegoNets& nets, const std::vector<bool>& paired,
                                                 bool periodic, double closure) {
  brep::StegoNets out = nets;
  bool any = false;
  for (std::size_t i = 0; i < nets.surfaces.size(); ++i) {
    const Geom_BSplineSurface& s = *nets.surfaces[i];
    if (paired[i]) continue;
    Handle(Geom_BSplineSurface) other;
    if (periodic) {
      other = brep::closed_form(s, closure);
    } else if (s.IsUPeriodic() || s.IsVPeriodic()) {
      other = Handle(Geom_BSplineSurface)::DownCast(s.Copy());
      if (s.IsUPeriodic()) other->SetUNotPeriodic();
      if (s.IsVPeriodic()) other->SetVNotPeriodic();
    }
    if (other.IsNull()) continue;
    out.surfaces[i] = other;
    any = true;
  }
  for (std::size_t i = 0; i < nets.curves.size(); ++i) {
    const Geom_BSplineCurve& c = *nets.curves[i];
    if (paired[nets.surfaces.size() + i] || c.IsPeriodic() != !periodic) continue;
    if (periodic && (c.Degree() < 2 || c.Pole(1).Distance(c.Pole(c.NbPoles())) > closure)) continue;
    const Handle(Geom_BSplineCurve) other = Handle(Geom_BSplineCurve)::DownCast(c.Copy());
    try {
      if (periodic) other->SetPeriodic();
      else other->SetNotPeriodic();
    } catch (const Standard_Failure&) {
      continue;  // knots that admit no periodic form: the net has no other form
    }
    out.curves[i] = other;
    any = true;
  }
  return any ? std::optional<brep::StegoNets>(std::move(out)) : std::nullopt;
}

/// Whether every slot of record primitive `k` fits a Möbius map on net `i` in one of `orientations`.
bool slots_read(const CoverRecord& record, std::size_t k, const brep::StegoNets& nets, std::size_t i,
                const std::vector<std::uint8_t>& orientations, const OffsetCode& code) {
  for (const SlotRecord& slot : record.slots) {
    if (slot.primitive != k) continue;
    const bool fits = std::any_of(orientations.begin(), orientations.end(), [&](std::uint8_t o) {
      return bool(brep::read_direction(record.primitives[k], slot_direction(slot), nets, i, o, code));
    });
    if (!fits) return false;
  }
  return true;
}

/// The instances of an assembly's slotted primitives other than the one its slots were read on
/// (brep::match reads the first found): each must carry the mark too, or the primitive is
/// modified (one instance's knots or weights changed).
/// Also, a primitive whose slots extraction's matcher left missing, but which verify's matcher
/// (the record's unmarked nets taken along, so other ties and registrations) paired, is present
/// when every slot fits a Möbius map on that net (occt__trj3_s1-id-203 moved: 2 primitives).
void judge_other_instances(const CoverRecord& record, const brep::StegoNets& nets, const OffsetCode& code,
                           const std::vector<brep::InstancePair>& instances,
                           const std::vector<std::optional<brep::Match>>& matches, std::vector<PrimitiveVerdict>& verdicts) {
  for (std::size_t k = 0; k < verdicts.size(); ++k)
    if (verdicts[k] == PrimitiveVerdict::missing && matches[k])
      verdicts[k] = slots_read(record, k, nets, matches[k]->stego_index, matches[k]->stego_orientations, code)
                        ? PrimitiveVerdict::reparameterized
                        : PrimitiveVerdict::modified;
  for (const brep::InstancePair& p : instances) {
    if (p.primitive >= verdicts.size() || !matches[p.primitive] || matches[p.primitive]->stego_index == p.stego_index) continue;
    if (!slots_read(record, p.primitive, nets, p.stego_index, p.orientations, code))
      verdicts[p.primitive] = std::max(verdicts[p.primitive], PrimitiveVerdict::modified);
  }
}

/// Unpaired suspect nets of an assembly seen in their part's frame (InstanceFrames): a net whose
/// sample poles agree with a primitive or unmarked net of `all` (within the matcher's tolerance)
/// is another instance of it, not an added net, and an unmarked net so found is not missing. A
/// slotted primitive takes the net only if every one of its slots fits a Möbius map there; one
/// that the matcher left without a net (a tie) is then reparameterized. A net that agrees with a
/// slotted primitive on which some slot fits no map, and with nothing else, is that primitive's
/// instance, modified. `verdicts` covers the slotted primitives, the first of `all`.
void pair_placed_nets(const CoverRecord& all, const CoverRecord& record, const brep::StegoNets& nets,
                      const InstanceFrames& frames, const OffsetCode& code,
                      std::vector<std::optional<brep::Match>>& matches, std::vector<bool>& paired,
                      std::vector<PrimitiveVerdict>& verdicts) {
  const double tol = no_motion_rel * (all.model_size > 0 ? all.model_size : 1.0);
  constexpr Placement identity{1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0};
  for (std::size_t i = 0; i < paired.size(); ++i) {
    if (paired[i]) continue;
    const bool listed = i < nets.placements.size() && !nets.placements[i].empty();
    std::optional<std::size_t> unreadable;  // a slotted primitive whose samples agree, no slot map
    for (const Placement& at : listed ? nets.placements[i] : std::vector<Placement>{identity}) {
      const brep::Similarity to_part = frames.to_part(at);
      // Primitives still without a net first: twin primitives (equal sample poles, a tie for the
      // matcher) each get one of their twin nets rather than all going to the first twin.
      std::vector<std::size_t> order(all.primitives.size());
      std::iota(order.begin(), order.end(), std::size_t{0});
      std::stable_partition(order.begin(), order.end(), [&](std::size_t k) {
        return k < verdicts.size() ? verdicts[k] == PrimitiveVerdict::missing : !matches[k];
      });
      for (std::size_t k : order) {
        if (paired[i]) break;
        const auto bits = samples_agree(all.primitives[k], nets, i, to_part, tol);
        if (!bits) continue;
        if (k < verdicts.size()) {
          if (!slots_read(record, k, nets, i, {*bits}, code)) {
            unreadable = k;
            continue;
          }
          if (verdicts[k] == PrimitiveVerdict::missing) verdicts[k] = PrimitiveVerdict::reparameterized;
        }
        paired[i] = true;
        if (!matches[k]) matches[k] = brep::Match{i, {*bits}, false};
      }
      if (paired[i]) break;
    }
    if (!paired[i] && unreadable) {
      paired[i] = true;
      verdicts[*unreadable] = PrimitiveVerdict::modified;
      if (!matches[*unreadable]) matches[*unreadable] = brep::Match{i, {}, false};
    }
  }
}

}  // namespace

// The suspect's B-spline nets, printed at the cover's scale, against every net the cover had
// (those with slots and those without): one of the cover's unmarked nets that the suspect lacks
// is missing, a suspect net in neither is added. A net that the matcher paired with a slotted
// primitive (also through its tolerant and registered passes) is never added. With a record of
// format 3, the unmarked nets go through the same matcher as the slotted ones (rounded and moved
// suspects pair them too); older records hold only their fingerprints, compared exactly.
// `choice` selects among equally good registrations (brep::match), `*choices` receives their number.
void compare_unmarked_nets(const CoverRecord& record, const brep::StegoNets& nets, const OffsetCode& code,
                           std::size_t choice, std::size_t* choices, std::vector<PrimitiveVerdict>& verdicts,
                           GeometryComparison& out, std::optional<brep::Similarity>& registration,
                           std::optional<InstanceFrames>& frames) {
  const bool detailed = std::all_of(record.unmarked_nets.begin(), record.unmarked_nets.end(),
                                    [](const NetRecord& n) { return !n.sample_poles.empty(); });
  const CoverRecord all = detailed ? with_unmarked_nets(record) : record;
  std::vector<brep::InstancePair> instances;
  std::vector<std::optional<brep::Match>> matches = brep::match(all, nets, choice, choices, &registration, &instances);
  std::vector<bool> paired(nets.surfaces.size() + nets.curves.size(), false);
  for (const auto& m : matches)
    if (m) paired[m->stego_index] = true;
  for (const brep::InstancePair& p : instances) paired[p.stego_index] = true;  // a primitive's other instances
  pair_twin_primitives(record, nets, code, registration, matches, paired, verdicts);
  if (detailed) {
    pair_ambiguous_nets(all, record.primitives.size(), nets, registration, matches, paired);
    // The reader makes a net periodic when it closes within Precision::Confusion(), and a copy
    // whose reals were rounded or rescaled closes a little more or less: its other form is
    // compared too (alternative_forms).
    const double closure = no_motion_rel * (record.model_size > 0 ? record.model_size : 1.0) *
                           (registration ? registration->scale : 1.0);
    for (bool periodic : {true, false})
      if (auto other = alternative_forms(nets, paired, periodic, closure))
        pair_ambiguous_nets(all, record.primitives.size(), *other, registration, matches, paired);
  }
  frames.reset();
  if (std::any_of(record.primitives.begin(), record.primitives.end(), [](const PrimitiveRecord& p) { return !p.instances.empty(); })) {
    frames = frames_of(record, nets, instances, registration);
    judge_other_instances(record, nets, code, instances, matches, verdicts);
    pair_placed_nets(detailed ? all : record, record, nets, *frames, code, matches, paired, verdicts);
  }
  std::multiset<Fingerprint> suspect_nets;
  const double size = record.model_size;
  for (std::size_t i = 0; i < nets.surfaces.size(); ++i)
    if (!paired[i]) suspect_nets.insert(brep::print_surface(*nets.surfaces[i], size).fingerprint);
  for (std::size_t i = 0; i < nets.curves.size(); ++i)
    if (!paired[nets.surfaces.size() + i]) suspect_nets.insert(brep::print_curve(*nets.curves[i], size).fingerprint);
  // A further copy of a slotted net is no news: the record keeps a slotted net's fingerprint
  // once, and leaves its duplicates out of unmarked_nets. Nor is a further copy of a suspect net
  // that was paired: a moved copy can hold one curve per edge where the cover shared one among
  // several edges (occt__bug24595_281390 moved and rescaled: 42 curves for the cover's 39).
  std::multiset<Fingerprint> cover_nets;
  for (const PrimitiveRecord& p : record.primitives) cover_nets.insert(p.fingerprint);
  for (std::size_t i = 0; i < paired.size() && !suspect_nets.empty(); ++i)
    if (paired[i])
      cover_nets.insert(i < nets.surfaces.size() ? brep::print_surface(*nets.surfaces[i], size).fingerprint
                                                 : brep::print_curve(*nets.curves[i - nets.surfaces.size()], size).fingerprint);
  if (detailed) {
    for (std::size_t k = record.primitives.size(); k < matches.size(); ++k) out.missing += !matches[k];
  } else {
    for (const NetRecord& n : record.unmarked_nets) {
      out.missing += !suspect_nets.count(n.fingerprint);
      cover_nets.insert(n.fingerprint);
    }
  }
  for (const Fingerprint& f : suspect_nets) out.added += !cover_nets.count(f);
}

}  // namespace knotmark::brep
