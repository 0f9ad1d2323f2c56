// Verify's geometry comparison (compare_geometry.h): the suspect's nets and faces against the
// cover's record under each equally good registration, keeping the one that explains the most.
#include "brep/compare_geometry.h"

#include <gp_Mat.hxx>
#include <gp_Quaternion.hxx>
#include <gp_Vec.hxx>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <optional>

#include "brep/compare_nets.h"
#include "brep/model.h"
#include "brep/occt_guard.h"

namespace knotmark::brep {

namespace {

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

}  // namespace

Result<GeometryComparison> compare_geometry(const CoverRecord& record, const TopoDS_Shape& suspect,
                                            const std::vector<SlotEvidence>& evidence, const OffsetCode& code,
                                            const FaceEntity& entity_of) {
  using Verdict = PrimitiveVerdict;
  std::vector<Verdict> verdict(record.primitives.size(), Verdict::identical);
  for (std::size_t k = 0; k < evidence.size(); ++k) {
    const SlotEvidence& e = evidence[k];
    Verdict v = e.symbol || e.erasure == "offset out of range" ? Verdict::reparameterized
                : e.erasure == "unchanged"                    ? Verdict::identical
                : e.erasure == "missing"                      ? Verdict::missing
                                                              : Verdict::modified;
    Verdict& p = verdict[record.slots[k].primitive];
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
  // A symmetric part moved as a whole has several equally good registrations (brep::match); the
  // one that leaves the fewest nets and faces unexplained is the comparison.
  auto problems = [](const GeometryComparison& g) {
    return g.missing + g.added + g.faces.modified + g.faces.missing + g.faces.added;
  };
  auto nets = occt::guarded("listing the suspect's nets", [&]() -> Result<brep::StegoNets> {
    return brep::all_nets(suspect);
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
      compare_unmarked_nets(record, *nets, code, choice, &choices, twin_verdicts, out, registration, frames);
      return {};
    });
    if (!nets_ok) return Unexpected(nets_ok.error());
    count(twin_verdicts, out);
    // A registration that moves no anchor beyond the face tolerance is no motion (a damaged
    // suspect can need one to pair its nets): faces are then compared as they are.
    if (registration && moves_the_model(record, *registration)) out.registration = registration_of(*registration);
    else registration.reset();
    if (record.faces) {
      auto faces = occt::guarded("comparing faces", [&]() -> Result<void> {
        compare_faces(suspect, entity_of, record, twin_verdicts,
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

}  // namespace knotmark::brep
