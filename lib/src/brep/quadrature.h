#pragma once
// Internal: area and volume of a face and of its marked copy by one fixed quadrature in the
// cover's parameters (the check's paired rule; docs/brep.md, "Area drift of a marked face").

#include <TopoDS_Face.hxx>
#include <gp_Pnt.hxx>

#include <optional>

#include "knotmark/math.h"

namespace knotmark::brep {

/// The area of a face and its volume relative to a point: (1/3)∫∫ (S − O)·(S_u × S_v) du dv,
/// negated on a reversed face (BRepGProp's convention, so that a closed shell sums to its volume).
struct FaceIntegrals {
  double area = 0, volume = 0;
};

/// The maps from the cover surface's parameters to the stego surface's: S'(u(x), v(y)) = S(x, y).
/// Default: the identity in both directions (an unmarked surface, or a face changed by its edges).
struct SurfaceMaps {
  MobiusMap u, v;
};

struct PairedIntegrals {
  FaceIntegrals cover, stego;
};

/// Gauss–Legendre points per segment of the paired rule (outer: along the pcurves, inner: in v).
/// Measured on trimmed B-spline faces against BRepGProp at eps 1e-12 (tests/brep/quadrature_test.cpp):
/// 8 points per knot span agree to ~1e-9 of the face, far below what a denominator needs, and the
/// comparison is node by node, so the order does not enter the drift.
inline constexpr int paired_gauss_order = 8;

/// The integrals of `cover` and of `stego` (its marked copy: same wires, edges and orientations,
/// surface S' = S reparameterized by `maps`), both by one rule over the cover's parametric domain:
/// Green's theorem along the cover's pcurves (split at their knots), Gauss–Legendre in v from a
/// base line to each boundary node (split at the surface's v-knots); the stego integrand is taken
/// at the mapped nodes with the chain-rule factor u'(x)·v'(y), so that a faithful mark agrees node
/// by node to rounding. `order` points per segment (supported: 4, 6, 8, 10, 12, 16, 20).
/// nullopt when the rule does not apply (an edge without pcurve, an unbounded natural face, a
/// surface other than B-spline or elementary, an unsupported order): integrate adaptively instead.
/// Throws Standard_Failure on OCCT failures (callers are guarded).
std::optional<PairedIntegrals> paired_integrals(const TopoDS_Face& cover, const TopoDS_Face& stego,
                                                const SurfaceMaps& maps, const gp_Pnt& origin, bool with_volume,
                                                int order = paired_gauss_order);

/// The same rule on one face alone (the cover side of paired_integrals).
std::optional<FaceIntegrals> face_integrals(const TopoDS_Face& face, const gp_Pnt& origin, bool with_volume,
                                            int order = paired_gauss_order);

}  // namespace knotmark::brep
