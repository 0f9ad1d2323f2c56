// The unmarked nets and face prints of a cover record, computed from the cover's shape.
#include "brep/record_extras.h"

#include <Geom_BSplineCurve.hxx>
#include <Geom_BSplineSurface.hxx>

#include <algorithm>
#include <array>
#include <cstdint>
#include <map>
#include <set>

#include "brep/face_print.h"

namespace knotmark::brep {

void note_unmarked_nets(const TopoDS_Shape& shape, CoverRecord& record) {
  std::set<Fingerprint> marked;
  for (const PrimitiveRecord& p : record.primitives) marked.insert(p.fingerprint);
  const StegoNets nets = all_nets(shape);
  auto note = [&](const NetPrint& print, PrimitiveKind kind, std::array<std::uint32_t, 4> structure,
                  const std::array<double, 3>& anchor) {
    if (!marked.count(print.fingerprint)) record.unmarked_nets.push_back({print.fingerprint, kind, structure, print.samples, anchor});
  };
  for (std::size_t i = 0; i < nets.surfaces.size(); ++i) {
    const Geom_BSplineSurface& s = *nets.surfaces[i];
    const RepeatedRows rep = repeated_rows(s);
    note(print_surface(s, record.model_size), PrimitiveKind::surface,
         {std::uint32_t(s.UDegree()), std::uint32_t(s.NbUPoles() - int(rep.u)), std::uint32_t(s.VDegree()),
          std::uint32_t(s.NbVPoles() - int(rep.v))},
         nets.anchors[i]);
  }
  for (std::size_t i = 0; i < nets.curves.size(); ++i) {
    const Geom_BSplineCurve& c = *nets.curves[i];
    note(print_curve(c, record.model_size), PrimitiveKind::curve,
         {std::uint32_t(c.Degree()), std::uint32_t(c.NbPoles()), 0, 0}, nets.anchors[nets.surfaces.size() + i]);
  }
  std::sort(record.unmarked_nets.begin(), record.unmarked_nets.end(),
            [](const NetRecord& a, const NetRecord& b) { return a.fingerprint < b.fingerprint; });
}

std::vector<TopoDS_Face> note_face_prints(const TopoDS_Shape& shape, Model& model) {
  CoverRecord& record = model.survey.record;
  std::map<const TopoDS_TShape*, std::uint32_t> primitive_of;
  for (std::size_t i = 0; i < model.primitives.size(); ++i)
    for (const TopoDS_Face& f : model.primitives[i].faces) primitive_of.emplace(f.TShape().get(), std::uint32_t(i));
  std::vector<FacePrint> prints;
  std::vector<TopoDS_Face> faces;
  for (PrintedFace& f : print_faces(shape, record.model_size)) {
    if (auto it = primitive_of.find(f.face.TShape().get()); it != primitive_of.end()) {
      f.print.primitive = it->second;
      f.print.parameter_values.clear();  // its slots judge its parameters (judge_same_face)
    }
    prints.push_back(std::move(f.print));
    faces.push_back(f.face);
  }
  record.faces = std::move(prints);
  return faces;
}

}  // namespace knotmark::brep
