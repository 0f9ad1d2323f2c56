#pragma once
// The exactness figures of a marked file against the file it was marked from, both read by OCCT.

#include <filesystem>

#include "support/same_shape.h"

namespace knotmark::test {

/// The exactness figures of `out` against the file it was marked from, both read again by OCCT
/// (as step.Corpus checks them: the reader rebuilds some pcurves, so area and volume go by the
/// integrator's noise, and the boundary figure, which reads those pcurves, is not asked). A file
/// without pcurves (cornetta) is projected anew by the reader, whose approximation moves area and
/// volume far more (step.Corpus's reader slack): there `with_properties` is false and the
/// in-memory check, which the splice reproduces bit for bit, stands for them.
inline void expect_exact(const std::filesystem::path& in, const std::filesystem::path& out, bool with_properties = true) {
  test_support::expect_same_shape(
      in, out, {.both_valid = true, .same_vertices = false, .tolerance_raise = std::nullopt, .properties = with_properties});
}

}  // namespace knotmark::test
