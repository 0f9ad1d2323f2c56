#pragma once
// Internal: embedding on an already discovered (and possibly filtered) model, for callers that
// narrow the primitives first (the STEP splice keeps only those whose entity it can rewrite).

#include <TopExp_Explorer.hxx>

#include <algorithm>
#include <cstdint>
#include <functional>
#include <map>
#include <span>
#include <string>
#include <vector>

#include "brep/model.h"

namespace knotmark::brep {

/// As knotmark::embed, on `model` = discover(shape) with some primitives (and their slots) left out.
Result<EmbedReport> embed_model(const Model& model, TopoDS_Shape& shape, std::span<const std::uint32_t> symbols,
                                const OffsetCode& code);

/// A changed face that a failed figure of the check belongs to, and the primitives of `model`
/// that changed it (its surface's and its edges' curves'): leaving those unmarked leaves the face
/// bit-identical to the cover's. Kinds: invalid after the mark (BRepCheck), carrying the area or
/// volume drift, or healed into another topology when OCCT reads the marked file (heal_check.h).
struct FaceBlame {
  enum class Kind : std::uint8_t { invalid, drift, reread } kind = Kind::invalid;
  int face = 0;                          ///< index in TopExp::MapShapes(shape, TopAbs_FACE), from 1
  std::string why;                       ///< e.g. "invalid when marked (SelfIntersectingWire)"
  std::vector<std::size_t> primitives;   ///< indices into model.primitives
};

/// The primitives of `model` that a face uses, in FaceBlame's sense: its surface's, and the curves
/// of its edges (first seen first).
class PrimitivesOfFaces {
 public:
  explicit PrimitivesOfFaces(const Model& model) {
    for (std::size_t i = 0; i < model.primitives.size(); ++i) {
      const Primitive& p = model.primitives[i];
      for (const TopoDS_Face& f : p.faces) of_[f.TShape().get()] = i;
      for (const TopoDS_Edge& e : p.edges) of_[e.TShape().get()] = i;
    }
  }
  std::vector<std::size_t> operator()(const TopoDS_Shape& face) const {
    std::vector<std::size_t> out;
    auto add = [&](const TopoDS_Shape& s) {
      if (auto it = of_.find(s.TShape().get()); it != of_.end() &&
          std::find(out.begin(), out.end(), it->second) == out.end())
        out.push_back(it->second);
    };
    add(face);
    for (TopExp_Explorer x(face, TopAbs_EDGE); x.More(); x.Next()) add(x.Current());
    return out;
  }

 private:
  std::map<const TopoDS_TShape*, std::size_t> of_;
};

/// check_mark(cover, shape) after embed_model(model, shape, ...), with `cover` a deep copy of the
/// shape taken before: the primitives compared are those of `model` (its record is the cover's),
/// so the cover is not discovered again. When `blame` is given and the topologies correspond, it
/// receives the changed faces that are invalid after the mark (kind invalid), and, when the area
/// or volume drift exceeds 1e-10, the faces that carry it (kind drift: the largest disagreements
/// until the rest is at most a tenth of the bound); nothing is computed for it when the check
/// passes. `maps` are the maps embed_model applied (EmbedReport::maps, parallel to
/// model.survey.record.slots); with AreaIntegrator::paired (the default) they let the area and
/// volume of each changed face and its copy be integrated by the paired rule (quadrature.h),
/// faces it does not apply to adaptively; AreaIntegrator::adaptive integrates all as check_mark.
/// `after_validity`, when given, is called once, on the calling thread, when validity and its
/// attribution are decided and their analyzers freed, before the integrals (the pipeline starts
/// its re-read there, so that the two largest allocations of an embed do not overlap); it must not
/// change the two shapes.
/// Errors as check_mark, and invalid_argument when maps.size() is not the model's slot count.
Result<MarkCheck> check_marked_model(const TopoDS_Shape& cover, const TopoDS_Shape& shape, const Model& model,
                                     std::span<const MobiusMap> maps, std::vector<FaceBlame>* blame = nullptr,
                                     AreaIntegrator integrator = AreaIntegrator::paired,
                                     const std::function<void()>& after_validity = {});

/// Test hook: while set, check_marked_model treats every changed face of the marked shape for
/// which it returns true (argument: its TopExp face index, from 1) as invalid after the mark.
/// Not thread-safe; for tests only.
void set_check_fault_for_testing(std::function<bool(int face)> fault);

}  // namespace knotmark::brep
