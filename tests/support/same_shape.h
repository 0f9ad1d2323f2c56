#pragma once
// The check that a marked file is its original's shape: both read again with plain OCCT and
// compared by check_mark, the failures added as gtest failures. Needs knotmark::knotmark.

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <optional>

#include "knotmark/brep.h"
#include "step/occt_reader.h"

namespace knotmark::test_support {

/// What is asked beyond the same faces and edges, no unmatched primitive, and every surface and
/// curve within 1e-12 of the model size by evaluation and by projection. The pcurve boundary
/// figure is never asked: on re-read OCCT rebuilds some pcurves by approximation.
struct SameShape {
  bool both_valid = false;     ///< both shapes valid; else only validity unchanged
  bool same_vertices = true;
  /// Largest raise of an edge or vertex tolerance, or nullopt for not asked.
  std::optional<double> tolerance_raise = 0.0;
  /// Area and volume within 1e-10 or, where OCCT's adaptive integrator cannot resolve that,
  /// within twice its own noise on the cover.
  bool properties = true;
};

inline void expect_same_shape(const std::filesystem::path& original, const std::filesystem::path& marked,
                              const SameShape& asked) {
  auto cover = step::read_step(original);
  auto stego = step::read_step(marked);
  ASSERT_TRUE(cover && stego);
  auto check = check_mark(cover->shape, stego->shape);
  ASSERT_TRUE(check) << check.error().message;
  const MarkCheck& c = *check;
  SCOPED_TRACE(c.summary());
  if (asked.both_valid) {
    EXPECT_TRUE(c.valid_before && c.valid_after);
  } else {
    EXPECT_EQ(c.valid_before, c.valid_after);
  }
  EXPECT_EQ(c.faces_before, c.faces_after);
  EXPECT_EQ(c.edges_before, c.edges_after);
  if (asked.same_vertices) {
    EXPECT_EQ(c.vertices_before, c.vertices_after);
  }
  if (asked.tolerance_raise) {
    EXPECT_LE(c.max_tolerance_raise, *asked.tolerance_raise);
  }
  EXPECT_EQ(c.primitives_unmatched, 0u);
  EXPECT_LE(c.max_eval_deviation_rel, 1e-12);
  EXPECT_LE(c.max_projection_deviation_rel, 1e-12);
  if (!asked.properties) return;
  EXPECT_LE(c.area_drift_rel, std::max(1e-10, 2 * c.area_noise_rel));
  EXPECT_LE(c.volume_drift_rel, std::max(1e-10, 2 * c.volume_noise_rel));
}

}  // namespace knotmark::test_support
