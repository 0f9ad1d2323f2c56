#pragma once
// Shapes built in code for the brep tests.

#include <TopoDS_Shape.hxx>

namespace knotmark::test {

TopoDS_Shape lofted_solid();          ///< ThruSections with smoothing: 4 B-spline side faces, 2 planar caps
TopoDS_Shape swept_solid();           ///< MakePipe of a B-spline-edged profile along a B-spline spine
TopoDS_Shape face_with_holes();       ///< a bicubic face with a B-spline hole and a polygonal hole
TopoDS_Shape closed_surface_face();   ///< a B-spline tube, closed in u with a seam, open in v
TopoDS_Shape assembly_of_three();     ///< one lofted solid instanced three times (one TShape)
TopoDS_Shape two_faces_one_surface(); ///< two faces on one Geom_BSplineSurface handle

}  // namespace knotmark::test
