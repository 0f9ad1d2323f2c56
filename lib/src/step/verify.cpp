// knotmark verify's geometry comparison (knotmark.h, compare_geometry): the STEP side, which reads
// the slots and names the suspect's faces by their STEP entities; the comparison itself is brep's
// (brep/compare_geometry.h).
#include <TopoDS_Face.hxx>

#include <cstdint>

#include "brep/compare_geometry.h"
#include "knotmark/knotmark.h"
#include "step/occt_reader.h"
#include "step/suspect_access.h"

namespace knotmark {

Result<GeometryComparison> compare_geometry(const Suspect& suspect, const Cover& cover) {
  auto evidence = read_slots(suspect, cover);
  if (!evidence) return Unexpected(evidence.error());
  const OffsetCode code = cover.record.settings.offset_code();
  const step::ReadModel& read = SuspectAccess::read(suspect);
  // A face is named by its surface's entity id, which the reader kept per face TShape.
  auto entity_of = [&read](const TopoDS_Face& face) -> std::uint64_t {
    const int* id = read.face_surface_id.Seek(step::topology_key(face));
    return id ? std::uint64_t(*id) : 0;
  };
  return brep::compare_geometry(cover.record, read.shape, *evidence, code, entity_of);
}

}  // namespace knotmark
