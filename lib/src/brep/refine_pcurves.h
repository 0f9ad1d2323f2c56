#pragma once
// Internal: a measurement copy of a face whose pcurves have knots where they cross the surface's
// knot lines, so that OCCT's adaptive BRepGProp integrates it right (docs/brep.md, "Area
// drift of a marked face"). BRepGProp_Gauss cuts the boundary integral only at a pcurve's own
// knots; across a knot line of the surface the integrand has a kink that its error estimate can
// miss (occt__trj3_s1-id-203: 1.4e-8 of the face at every eps).

#include <Geom2d_BSplineCurve.hxx>
#include <Geom2d_Curve.hxx>
#include <Geom_BSplineSurface.hxx>
#include <TopoDS_Face.hxx>

#include <vector>

namespace knotmark::brep {

/// The parameters in (first, last) where the pcurve's u crosses one of `surface`'s u-knot lines or
/// its v one of the v-knot lines (interior knots; every knot, repeated by the period, in a
/// periodic direction), sorted, without those closer than the crossing gap to a pcurve knot, to an
/// end or to each other. Errors: none (OCCT failures propagate).
std::vector<double> knot_line_crossings(const Geom2d_BSplineCurve& pcurve, double first, double last,
                                        const Geom_BSplineSurface& surface);

/// `pcurve` (a B-spline, a Bézier, a line, or one of these trimmed) as a B-spline copy with a
/// simple knot inserted at every crossing on [first, last]: the same points at the same parameters
/// up to rounding. Null when there is no crossing or the pcurve is of another kind (left as it is).
Handle(Geom2d_BSplineCurve) refined_at_knot_lines(const Handle(Geom2d_Curve)& pcurve, double first, double last,
                                                  const Geom_BSplineSurface& surface);

/// `face` itself when no pcurve of it needs a knot (or its surface is not a B-spline), else a copy
/// (new topology sharing the geometry) whose pcurves are the refined ones, with the same ranges
/// and orientations. The caller's face and its edges are never modified. Only for integrals:
/// the copy has no neighbours. Errors: none (OCCT failures propagate).
TopoDS_Face knot_line_refined(const TopoDS_Face& face);

}  // namespace knotmark::brep
