#pragma once
// Internal: per-face prints (knotmark/record.h FacePrint) and the matching of a suspect's faces
// to a cover's by those prints (docs/brep.md, "Face prints").

#include <Geom_BSplineSurface.hxx>
#include <TopoDS_Face.hxx>
#include <TopoDS_Shape.hxx>

#include <array>
#include <cstddef>
#include <functional>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "brep/similarity.h"
#include "knotmark/record.h"

namespace knotmark::brep {

struct PrintedFace {
  TopoDS_Face face;  ///< the face TShape, unlocated
  FacePrint print;   ///< entity and primitive left for the caller (they need the STEP side)
};

/// `s` in the periodic form that the STEP reader gives a surface closed within
/// Precision::Confusion() (ShapeCustom_Surface::ConvertToPeriodic), here for one closed within
/// `tolerance`: a copy whose reals were rounded no longer closes within 1e-7 and is read with
/// other pole and knot counts (occt__bug24595_281390: 62 V poles instead of the cover's 60
/// periodic ones). Null when `s` gains no periodic direction. Throws Standard_Failure.
Handle(Geom_BSplineSurface) closed_form(const Geom_BSplineSurface& s, double tolerance);

/// One print per face TShape of `shape`, in exploration order (TopExp::MapShapes), at the
/// quantum of `model_size`. With `to_cover`, the geometry is printed as moved by it (a suspect
/// registered onto its cover); the B-spline net fingerprint stays the unmoved net's.
/// Throws Standard_Failure (callers are guarded).
std::vector<PrintedFace> print_faces(const TopoDS_Shape& shape, double model_size,
                                     const std::optional<Similarity>& to_cover = std::nullopt);

/// A face's location in the model as a row-major 3×4 placement (as PrimitiveRecord::instances).
using FacePlacement = std::array<double, 12>;

/// One print per located face of `shape` (every assembly instance apart, `instances` 1), in
/// exploration order: occurrence k is printed from its unlocated face, moved by
/// `to_part(location of occurrence k)` (the suspect's instance seen in the cover's frame of its
/// part; nullopt: as it is). Occurrences of one face with the same motion are printed once.
/// Throws Standard_Failure (callers are guarded).
std::vector<PrintedFace> print_face_instances(
    const TopoDS_Shape& shape, double model_size,
    const std::function<std::optional<Similarity>(const FacePlacement&)>& to_part);

/// The parameterizations of two prints of the same surface agree: equal parameter hashes, or
/// (both with parameter values) equal counts and values within the face tolerance.
bool same_parameters(const FacePrint& cover, const FacePrint& suspect);

/// A cover face and the suspect face found for it.
struct FacePair {
  std::optional<std::size_t> cover, suspect;  ///< at least one is set
  bool same = false;  ///< the same surface and boundary (else: a face at the same place that differs)
  std::string why;    ///< for a pair that is not the same: what differs
};

/// Pairs cover and suspect prints (made at the same quantum): equal prints first, then prints
/// equal within re-export rounding, then faces at the same place (same boundary, or same surface
/// and overlapping boundary) that differ. One entry per cover face in cover order (suspect empty:
/// missing), then one per unpaired suspect face (cover empty: added).
std::vector<FacePair> match_faces(std::span<const FacePrint> cover, std::span<const FacePrint> suspect);

}  // namespace knotmark::brep
