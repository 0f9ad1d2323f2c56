#pragma once
// Internal: the stages of discover (primitives.cpp). The nets of a shape are gathered into
// candidates (candidates.cpp), ruled out where a map would not be exact (eligibility.cpp), and
// the remaining slots numbered in the canonical order (slot_order.cpp; docs/brep.md, "Order").

#include <TopTools_IndexedDataMapOfShapeListOfShape.hxx>
#include <TopTools_IndexedMapOfShape.hxx>
#include <gp_Pnt.hxx>

#include <array>
#include <cstdint>
#include <map>
#include <optional>
#include <vector>

#include "brep/model.h"

namespace knotmark::brep {

/// A surface or curve being surveyed, and why each direction (u, v; a curve uses u) carries no slot.
struct Candidate {
  Primitive p;
  std::optional<SkipReason> problem[2];
  /// Whether the candidate keeps a slot in some direction.
  [[nodiscard]] bool markable() const;
};

/// Every surface and curve of a shape, each geometry handle once; placeholders without a handle
/// stand for non-B-spline geometry, so that indices follow the handles' first appearance.
struct Candidates {
  std::vector<Candidate> surfaces, curves;
  std::map<const Standard_Transient*, std::size_t> surface_index;  ///< basis surface -> surfaces
  std::map<const TopoDS_TShape*, std::size_t> edge_curve;          ///< edge TShape -> curves
};

// Nets (candidates.cpp).

/// The primitives of `shape` by shared handle, over its unlocated face and edge TShapes (a handle
/// shared by several faces or edges is one primitive, so that one map marks all of them), with
/// the direction and curve problems already known; skips without a candidate go to `skipped`.
Candidates gather_candidates(const TopoDS_Shape& shape, const TopTools_IndexedMapOfShape& faces,
                             std::vector<SkippedPrimitive>& skipped);

// Eligibility (eligibility.cpp).

/// Why a surface direction cannot be mapped: periodic, closed (or its end rows coincide), unclamped.
std::optional<SkipReason> direction_problem(const Geom_BSplineSurface& s, bool u);
/// Why a curve cannot be mapped: periodic, closed (or its ends coincide), unclamped.
std::optional<SkipReason> curve_problem(const Geom_BSplineCurve& c);
/// Rules out surfaces whose stored pcurves have no exact image under a surface map.
void rule_out_surface_pcurves(Candidates& candidates);
/// Rules out a curve one of whose uses has a pcurve without an exact B-spline form, strays from
/// its 3D curve beyond the edge tolerance somewhere, or crosses its wire. Only reads the shape.
void check_curve_uses(Candidate& curve);
/// Rules out directions whose reference knot cannot reach the largest offset of `code`.
void rule_out_unreachable(Candidates& candidates, const OffsetCode& code);
/// Rules out nets identical to another at the same place: extraction could not tell them apart.
void rule_out_duplicates(Candidates& candidates, double model_size, double key_size);
/// Appends the ruled-out directions of B-spline candidates to `skipped`, surfaces then curves.
void list_ruled_out(const Candidates& candidates, std::vector<SkippedPrimitive>& skipped);

// Order (slot_order.cpp).

/// Order keys are rounded to this fraction of the model size (lengths) or its square (areas), so
/// that float noise does not reorder faces; see docs/brep.md for the boundary risk.
inline constexpr double order_quantum_rel = 1e-6;
/// `x` in whole quanta.
std::int64_t quantized(double x, double quantum);

/// What a face's order key is made of, before the model centre is known.
struct FaceMeasure {
  double area = 0;
  gp_Pnt centre;
  std::int64_t kind = -1;
};
FaceMeasure face_measure(const TopoDS_Face& f);

/// Appends the markable candidates to `model` in the canonical order, with their slots: a
/// depth-first forest over the located `faces` by their keys (`measures` and `centre`), each
/// face's surface and then its edges' curves, then the free edges.
void add_in_order(const Candidates& candidates, const TopoDS_Shape& shape, const TopTools_IndexedMapOfShape& faces,
                  const std::vector<FaceMeasure>& measures, const gp_Pnt& centre, double key_size, Model& model);

}  // namespace knotmark::brep
