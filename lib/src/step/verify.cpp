// knotmark verify's geometry comparison (knotmark.h, compare_geometry): the suspect's nets and
// faces against the cover's record, after undoing a registration of a moved suspect, and, for an
// assembly, instance by instance in each part's frame.
#include <Geom_BSplineCurve.hxx>
#include <Geom_BSplineSurface.hxx>
#include <gp_Mat.hxx>
#include <gp_Quaternion.hxx>
#include <gp_Vec.hxx>

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>
#include <numeric>
#include <optional>
#include <set>
#include <vector>

#include "brep/face_print.h"
#include "brep/model.h"
#include "brep/occt_guard.h"
#include "knotmark/knotmark.h"
#include "step/occt_reader.h"
#include "step/suspect_access.h"

namespace knotmark {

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

const char* to_string(FaceVerdict verdict) noexcept {
  switch (verdict) {
    case FaceVerdict::identical: return "identical";
    case FaceVerdict::reparameterized: return "reparameterized";
    case FaceVerdict::modified: return "modified";
    case FaceVerdict::missing: return "missing";
    case FaceVerdict::added: return "added";
  }
  return "modified";
}

namespace {

/// A primitive is as good as its worst slot.
enum class PrimitiveVerdict { identical, reparameterized, modified, missing };

// The verdict of a face pair whose prints say "same point set, same boundary": the slots of its
// surface decide identical or reparameterized when it has any, else its parameters' hash; then
// the number of assembly instances must agree.
void judge_same_face(const FacePrint& cover, const FacePrint& suspect, const std::vector<PrimitiveVerdict>& primitives,
                     FaceComparison& out) {
  if (cover.primitive && *cover.primitive < primitives.size()) {
    switch (primitives[*cover.primitive]) {
      case PrimitiveVerdict::identical: out.verdict = FaceVerdict::identical; break;
      case PrimitiveVerdict::reparameterized: out.verdict = FaceVerdict::reparameterized; out.why = "Möbius reparameterization"; break;
      case PrimitiveVerdict::modified:
        out.verdict = FaceVerdict::modified;
        out.why = "knots or weights that no Möbius map explains";
        break;
      case PrimitiveVerdict::missing:
        out.verdict = FaceVerdict::modified;
        out.why = "its control net is not in the suspect";
        break;
    }
  } else if (brep::same_parameters(cover, suspect)) {
    out.verdict = FaceVerdict::identical;
  } else if (cover.kind == SurfaceKind::bspline || cover.kind == SurfaceKind::bezier) {
    // No slot, so no recorded knots to fit a map to; the mark never touches such a surface.
    out.verdict = FaceVerdict::modified;
    out.why = "other knots or weights on a surface without slots";
  } else {
    out.verdict = FaceVerdict::reparameterized;
    out.why = "other placement of the same surface";
  }
  if (cover.instances != suspect.instances) {
    out.verdict = FaceVerdict::modified;
    out.why = "assembly instances " + std::to_string(cover.instances) + " -> " + std::to_string(suspect.instances);
  }
}

/// How far a registration may move the cover's anchors and still be no motion: the net matching's
/// tolerance.
constexpr double no_motion_rel = brep::net_match_tolerance_rel;

bool moves_the_model(const CoverRecord& record, const brep::Similarity& t) {
  const double size = record.model_size > 0 ? record.model_size : 1.0;
  for (const PrimitiveRecord& p : record.primitives) {
    const brep::Point3 moved = t.apply(p.anchor);
    if (std::hypot(moved[0] - p.anchor[0], moved[1] - p.anchor[1], moved[2] - p.anchor[2]) > no_motion_rel * size)
      return true;
  }
  return false;
}

Registration registration_of(const brep::Similarity& t) {
  const auto& r = t.rotation;
  gp_Mat m(r[0][0], r[0][1], r[0][2], r[1][0], r[1][1], r[1][2], r[2][0], r[2][1], r[2][2]);
  gp_Vec axis;
  double angle = 0;
  gp_Quaternion(m).GetVectorAndAngle(axis, angle);
  Registration out;
  out.scale = t.scale;
  out.angle_deg = angle * 180.0 / std::numbers::pi;
  if (axis.Magnitude() > 0) out.axis = {axis.X() / axis.Magnitude(), axis.Y() / axis.Magnitude(), axis.Z() / axis.Magnitude()};
  out.translation = t.shift;
  return out;
}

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

using Placement = std::array<double, 12>;

/// How far two placements' entries may differ and be the same location: rotation entries of 1,
/// translations as a fraction of the model size (a location re-read from 17-digit reals is
/// exact to ~1e-15, far inside the net matching tolerance).
constexpr double same_place_rel = 1e-7;

bool same_place(const Placement& a, const Placement& b, double size) {
  for (std::size_t k = 0; k < a.size(); ++k)
    if (std::abs(a[k] - b[k]) > (k % 4 == 3 ? same_place_rel * size : same_place_rel)) return false;
  return true;
}

/// `t` as a row-major 3×4 matrix (scale · rotation | shift), the inverse of brep::similarity_of.
Placement placement_of(const brep::Similarity& t) {
  Placement m{};
  for (std::size_t r = 0; r < 3; ++r) {
    for (std::size_t c = 0; c < 3; ++c) m[4 * r + c] = t.scale * t.rotation[r][c];
    m[4 * r + 3] = t.shift[r];
  }
  return m;
}

/// Where the suspect's assembly instances lie in the cover. A suspect net or face placed at L' in
/// the suspect's model is L_i · g in the cover's model (T the registration, cover → suspect), so
/// its own geometry g' is seen in the cover's frame of its part as L_i⁻¹ · T⁻¹ · L' · g'. L_i, the
/// cover instance it is, is learned from the instances that brep::match paired in the model's
/// frame; a placement with none learned (a part without a paired net) is taken to be where a
/// moved copy keeps it: L_i = L' (BRepBuilderAPI_Transform and the STEP writer keep an instance's
/// location and move its geometry by L⁻¹·T·L), unless the learned ones say that the suspect's
/// part geometry is the cover's (the motion went into the locations, L' = T · L_i).
struct InstanceFrames {
  brep::Similarity to_cover;  ///< T⁻¹ (identity without registration)
  std::vector<std::pair<Placement, Placement>> cover_of;  ///< suspect placement -> cover location
  bool geometry_moved = true;  ///< for placements with none learned: L_i = L' (else L' = T · L_i)

  brep::Similarity to_part(const Placement& at) const {
    const brep::Similarity model = brep::compose(to_cover, brep::similarity_of(at));  // T⁻¹ · L'
    for (const auto& [suspect, cover] : cover_of)
      if (suspect == at) return brep::compose(brep::similarity_of(cover).inverse(), model);
    return geometry_moved ? brep::compose(brep::similarity_of(at).inverse(), model) : brep::Similarity{};
  }
};

/// The frames of an assembly suspect from the instances paired by brep::match. A suspect
/// placement that holds two different cover locations (an assembly flattened into one frame, as
/// IGES does) is left to the default.
InstanceFrames frames_of(const CoverRecord& record, const brep::StegoNets& nets,
                         const std::vector<brep::InstancePair>& pairs, const std::optional<brep::Similarity>& registration) {
  InstanceFrames f;
  if (registration) f.to_cover = registration->inverse();
  const double size = record.model_size > 0 ? record.model_size : 1.0;
  std::vector<Placement> conflicting;
  std::size_t kept = 0, moved_location = 0;  // pairs with L' = L_i, and with T⁻¹ · L' = L_i
  for (const brep::InstancePair& p : pairs) {
    if (p.primitive >= record.primitives.size() || p.instance >= record.primitives[p.primitive].instances.size()) continue;
    if (p.stego_index >= nets.placements.size() || p.placement >= nets.placements[p.stego_index].size()) continue;
    const Placement& at = nets.placements[p.stego_index][p.placement];
    const Placement& cover = record.primitives[p.primitive].instances[p.instance];
    kept += same_place(at, cover, size);
    moved_location += same_place(placement_of(brep::compose(f.to_cover, brep::similarity_of(at))), cover, size);
    if (std::find(conflicting.begin(), conflicting.end(), at) != conflicting.end()) continue;
    auto known = std::find_if(f.cover_of.begin(), f.cover_of.end(), [&](const auto& e) { return e.first == at; });
    if (known == f.cover_of.end()) {
      f.cover_of.emplace_back(at, cover);
    } else if (!same_place(known->second, cover, size)) {
      conflicting.push_back(at);
      f.cover_of.erase(known);
    }
  }
  f.geometry_moved = kept >= moved_location;
  return f;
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

// `to_cover`: the registration of a moved suspect, undone before printing its faces. With
// `frames` (an assembly), every instance is compared on its own: a cover face placed N times is
// N faces, and each suspect face is printed in its part's frame (InstanceFrames).
void compare_faces(const Suspect& suspect, const Cover& cover, const std::vector<PrimitiveVerdict>& primitives,
                   const std::optional<brep::Similarity>& to_cover, const InstanceFrames* frames,
                   GeometryComparison& out) {
  const std::vector<FacePrint>& recorded = *cover.record.faces;
  std::vector<FacePrint> cover_faces;
  std::vector<std::size_t> recorded_index;  // cover_faces -> recorded
  if (frames) {
    for (std::size_t k = 0; k < recorded.size(); ++k)
      for (std::uint32_t n = 0; n < std::max(recorded[k].instances, 1u); ++n) {
        cover_faces.push_back(recorded[k]);
        cover_faces.back().instances = 1;
        recorded_index.push_back(k);
      }
  } else {
    cover_faces = recorded;
    for (std::size_t k = 0; k < recorded.size(); ++k) recorded_index.push_back(k);
  }
  const step::ReadModel& read = SuspectAccess::read(suspect);
  std::vector<FacePrint> suspect_faces;
  std::vector<brep::PrintedFace> printed =
      frames ? brep::print_face_instances(read.shape, cover.record.model_size,
                                          [&](const brep::FacePlacement& at) -> std::optional<brep::Similarity> {
                                            return frames->to_part(at);
                                          })
             : brep::print_faces(read.shape, cover.record.model_size, to_cover);
  for (brep::PrintedFace& f : printed) {
    if (const int* id = read.face_surface_id.Seek(step::topology_key(f.face))) f.print.entity = std::uint64_t(*id);
    suspect_faces.push_back(std::move(f.print));
  }
  out.faces_compared = true;
  for (const brep::FacePair& pair : brep::match_faces(cover_faces, suspect_faces)) {
    FaceComparison c;
    if (pair.cover) c.cover_face = recorded_index[*pair.cover];
    c.suspect_face = pair.suspect;
    const FacePrint* a = pair.cover ? &cover_faces[*pair.cover] : nullptr;
    const FacePrint* b = pair.suspect ? &suspect_faces[*pair.suspect] : nullptr;
    c.kind = a ? a->kind : b->kind;
    c.cover_entity = a ? a->entity : 0;
    c.suspect_entity = b ? b->entity : 0;
    if (!b) {
      c.verdict = FaceVerdict::missing;
      c.why = "no face of the suspect there";
    } else if (!a) {
      c.verdict = FaceVerdict::added;
      c.why = pair.why;
    } else if (!pair.same) {
      c.verdict = FaceVerdict::modified;
      c.why = pair.why;
    } else {
      judge_same_face(*a, *b, primitives, c);
    }
    FaceCounts& n = out.faces;
    switch (c.verdict) {
      case FaceVerdict::identical: ++n.identical; break;
      case FaceVerdict::reparameterized: ++n.reparameterized; break;
      case FaceVerdict::modified: ++n.modified; break;
      case FaceVerdict::missing: ++n.missing; break;
      case FaceVerdict::added: ++n.added; break;
    }
    out.face_list.push_back(std::move(c));
  }
}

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

}  // namespace

Result<GeometryComparison> compare_geometry(const Suspect& suspect, const Cover& cover) {
  auto evidence = read_slots(suspect, cover);
  if (!evidence) return Unexpected(evidence.error());
  using Verdict = PrimitiveVerdict;
  std::vector<Verdict> verdict(cover.record.primitives.size(), Verdict::identical);
  for (std::size_t k = 0; k < evidence->size(); ++k) {
    const SlotEvidence& e = (*evidence)[k];
    Verdict v = e.symbol || e.erasure == "offset out of range" ? Verdict::reparameterized
                : e.erasure == "unchanged"                    ? Verdict::identical
                : e.erasure == "missing"                      ? Verdict::missing
                                                              : Verdict::modified;
    Verdict& p = verdict[cover.record.slots[k].primitive];
    p = std::max(p, v);
  }
  auto count = [](const std::vector<Verdict>& verdicts, GeometryComparison& g) {
    for (Verdict v : verdicts) {
      g.identical += v == Verdict::identical;
      g.reparameterized += v == Verdict::reparameterized;
      g.modified += v == Verdict::modified;
      g.missing += v == Verdict::missing;
    }
  };
  const OffsetCode code = cover.record.settings.offset_code();
  // A symmetric part moved as a whole has several equally good registrations (brep::match); the
  // one that leaves the fewest nets and faces unexplained is the comparison.
  auto problems = [](const GeometryComparison& g) {
    return g.missing + g.added + g.faces.modified + g.faces.missing + g.faces.added;
  };
  auto nets = occt::guarded("listing the suspect's nets", [&]() -> Result<brep::StegoNets> {
    return brep::all_nets(SuspectAccess::shape(suspect));
  });
  if (!nets) return Unexpected(nets.error());
  std::optional<GeometryComparison> best;
  std::size_t choices = 1;
  for (std::size_t choice = 0; choice < std::min(choices, max_registration_choices); ++choice) {
    GeometryComparison out;
    std::vector<Verdict> twin_verdicts = verdict;  // twins paired by their slots (pair_twin_primitives)
    std::optional<brep::Similarity> registration;
    std::optional<InstanceFrames> frames;  // an assembly: faces compared per instance
    auto nets_ok = occt::guarded("comparing nets", [&]() -> Result<void> {
      compare_unmarked_nets(cover.record, *nets, code, choice, &choices, twin_verdicts, out, registration, frames);
      return {};
    });
    if (!nets_ok) return Unexpected(nets_ok.error());
    count(twin_verdicts, out);
    // A registration that moves no anchor beyond the face tolerance is no motion (a damaged
    // suspect can need one to pair its nets): faces are then compared as they are.
    if (registration && moves_the_model(cover.record, *registration)) out.registration = registration_of(*registration);
    else registration.reset();
    if (cover.record.faces) {
      auto faces = occt::guarded("comparing faces", [&]() -> Result<void> {
        compare_faces(suspect, cover, twin_verdicts,
                      registration ? std::optional<brep::Similarity>(registration->inverse()) : std::nullopt,
                      frames ? &*frames : nullptr, out);
        return {};
      });
      if (!faces) return Unexpected(faces.error());
    }
    if (!best || problems(out) < problems(*best)) best = std::move(out);
    if (problems(*best) == 0) break;
  }
  return *best;
}
}  // namespace knotmark
