#pragma once
// Internal: embedding on an already discovered (and possibly filtered) model, for callers that
// narrow the primitives first (the STEP splice keeps only those whose entity it can rewrite).

#include <cstdint>
#include <span>

#include "brep/model.h"

namespace knotmark::brep {

/// As knotmark::embed, on `model` = discover(shape) with some primitives (and their slots) left out.
Result<EmbedReport> embed_model(const Model& model, TopoDS_Shape& shape, std::span<const std::uint32_t> symbols,
                                const OffsetCode& code);

/// check_mark(cover, shape) after embed_model(model, shape, ...), with `cover` a deep copy of the
/// shape taken before: the primitives compared are those of `model` (its record is the cover's),
/// so the cover is not discovered again. Errors as check_mark.
Result<MarkCheck> check_marked_model(const TopoDS_Shape& cover, const TopoDS_Shape& shape, const Model& model);

}  // namespace knotmark::brep
