// inspect_file: what a STEP file holds (header, products, faces by surface type) and what it
// can carry (slots, skipped primitives, capacity).
#include <BRepAdaptor_Surface.hxx>
#include <GeomAbs_SurfaceType.hxx>
#include <TopExp.hxx>
#include <TopTools_IndexedMapOfShape.hxx>
#include <TopoDS.hxx>

#include <string>
#include <string_view>

#include "brep/occt_guard.h"
#include "knotmark/knotmark.h"
#include "step/load.h"
#include "step/suspect_access.h"

namespace knotmark {

namespace fs = std::filesystem;

namespace {

std::string surface_kind(const TopoDS_Face& face) {
  switch (BRepAdaptor_Surface(face, Standard_False).GetType()) {
    case GeomAbs_Plane: return "plane";
    case GeomAbs_Cylinder: return "cylinder";
    case GeomAbs_Cone: return "cone";
    case GeomAbs_Sphere: return "sphere";
    case GeomAbs_Torus: return "torus";
    case GeomAbs_BezierSurface: return "bezier";
    case GeomAbs_BSplineSurface: return "bspline";
    case GeomAbs_SurfaceOfRevolution: return "revolution";
    case GeomAbs_SurfaceOfExtrusion: return "extrusion";
    case GeomAbs_OffsetSurface: return "offset";
    default: return "other";
  }
}

std::size_t count_type(const step::Part21File& file, std::string_view type) {
  std::size_t n = 0;
  for (const auto& inst : file.instances()) n += file.type_name(inst) == type;
  return n;
}

}  // namespace

Result<Inspection> inspect_file(const fs::path& path, const MarkOptions& options) {
  if (auto ok = validate(options.settings); !ok) return Unexpected(ok.error());
  auto loaded = step::load(path, options.settings.offset_code());
  if (!loaded) return Unexpected(loaded.error());
  const step::Loaded& l = *loaded;
  Inspection out;
  out.schema = l.read.info.schema;
  out.originating_system = l.read.info.originating_system;
  out.preprocessor = l.read.info.preprocessor;
  out.length_unit = l.read.info.length_unit;
  out.bytes = l.file.bytes().size();
  out.instances = l.file.instances().size();
  out.products = count_type(l.file, "PRODUCT");
  out.assembly_usages = count_type(l.file, "NEXT_ASSEMBLY_USAGE_OCCURRENCE");
  return occt::guarded("inspecting", [&]() -> Result<Inspection> {
    TopTools_IndexedMapOfShape faces, edges;
    TopExp::MapShapes(l.read.shape, TopAbs_FACE, faces);
    TopExp::MapShapes(l.read.shape, TopAbs_EDGE, edges);
    out.faces = std::size_t(faces.Extent());
    out.edges = std::size_t(edges.Extent());
    for (int i = 1; i <= faces.Extent(); ++i) ++out.faces_by_surface[surface_kind(TopoDS::Face(faces(i)))];
    out.surface_slots = l.model.survey.surface_slots;
    out.curve_slots = l.model.survey.curve_slots;
    for (const SkippedPrimitive& s : l.model.survey.skipped) ++out.skipped_by_reason[to_string(s.reason)];
    auto capacity = knotmark::capacity(l.model.survey.slots(), options.settings.codec_params());
    if (!capacity) return Unexpected(capacity.error());
    out.capacity = *capacity;
    return out;
  });
}

}  // namespace knotmark
