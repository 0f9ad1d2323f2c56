#pragma once
// Whether the pcurves of a STEP file, as written, share their edge curve's parameter: for every
// SURFACE_CURVE with a PCURVE on a B-spline surface, |S(p(t)) − C(t)| over the 3D curve's range,
// with S, p and C built from the file's entities by OCCT's own StepToGeom (no transfer, no
// healing). OCCT's reader keeps a pcurve only when that holds (XSAlgo_AlgoContainer::CheckPCurve
// projects a new one otherwise), so a mark must keep it wherever the original had it.

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>

#include <BRepBndLib.hxx>
#include <Bnd_Box.hxx>
#include <Geom2d_Curve.hxx>
#include <Geom_BSplineSurface.hxx>
#include <Geom_BoundedCurve.hxx>
#include <Geom_Curve.hxx>
#include <IFSelect_ReturnStatus.hxx>
#include <Precision.hxx>
#include <STEPControl_Reader.hxx>
#include <StepData_StepModel.hxx>
#include <StepGeom_Curve.hxx>
#include <StepGeom_HArray1OfPcurveOrSurface.hxx>
#include <StepGeom_Pcurve.hxx>
#include <StepGeom_Surface.hxx>
#include <StepGeom_SurfaceCurve.hxx>
#include <StepRepr_DefinitionalRepresentation.hxx>
#include <StepRepr_HArray1OfRepresentationItem.hxx>
#include <StepToGeom.hxx>
#include <Standard_Failure.hxx>
#include <TopoDS_Shape.hxx>

namespace knotmark::test {

/// The diagonal of a shape's bounding box: the size pcurve_deviations' figures are relative to.
inline double box_diagonal(const TopoDS_Shape& shape) {
  Bnd_Box box;
  BRepBndLib::Add(shape, box);
  return std::sqrt(box.SquareExtent());
}

/// Per PCURVE entity id (on a B-spline surface, of a SURFACE_CURVE with a bounded 3D curve): the
/// largest |S(p(t)) − C(t)| over 17 points of the range both define, relative to `size`.
inline std::map<int, double> pcurve_deviations(const std::filesystem::path& file, double size) {
  std::map<int, double> deviations;
  STEPControl_Reader reader;
  if (reader.ReadFile(file.c_str()) != IFSelect_RetDone) return deviations;
  const Handle(StepData_StepModel) model = reader.StepModel();
  for (int i = 1; i <= model->NbEntities(); ++i) {
    const auto sc = Handle(StepGeom_SurfaceCurve)::DownCast(model->Value(i));
    if (sc.IsNull() || sc->AssociatedGeometry().IsNull()) continue;
    try {
      const Handle(Geom_BoundedCurve) curve = Handle(Geom_BoundedCurve)::DownCast(StepToGeom::MakeCurve(sc->Curve3d()));
      if (curve.IsNull()) continue;
      for (int k = 1; k <= sc->NbAssociatedGeometry(); ++k) {
        const Handle(StepGeom_Pcurve) pc = sc->AssociatedGeometryValue(k).Pcurve();
        if (pc.IsNull() || pc->ReferenceToCurve().IsNull() || pc->ReferenceToCurve()->NbItems() < 1) continue;
        const auto surface = Handle(Geom_BSplineSurface)::DownCast(StepToGeom::MakeSurface(pc->BasisSurface()));
        const auto item = Handle(StepGeom_Curve)::DownCast(pc->ReferenceToCurve()->ItemsValue(1));
        const Handle(Geom2d_Curve) p = item.IsNull() ? nullptr : StepToGeom::MakeCurve2d(item);
        if (surface.IsNull() || p.IsNull()) continue;
        // Over the curve's range, or the part of it where a bounded pcurve is defined (an edge
        // uses a piece of its curve, and a pcurve may be given over that piece only).
        double t0 = curve->FirstParameter(), t1 = curve->LastParameter();
        if (!Precision::IsInfinite(p->FirstParameter())) t0 = std::max(t0, p->FirstParameter());
        if (!Precision::IsInfinite(p->LastParameter())) t1 = std::min(t1, p->LastParameter());
        if (!(t0 < t1)) continue;
        double worst = 0;
        for (int j = 0; j <= 16; ++j) {
          const double t = t0 + (t1 - t0) * j / 16.0;
          const gp_Pnt2d uv = p->Value(t);
          worst = std::max(worst, surface->Value(uv.X(), uv.Y()).Distance(curve->Value(t)));
        }
        deviations[model->IdentLabel(pc)] = worst / size;
      }
    } catch (const Standard_Failure&) {
      continue;  // an entity OCCT cannot build is no pair to compare
    }
  }
  return deviations;
}

}  // namespace knotmark::test
