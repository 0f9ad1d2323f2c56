#pragma once
// The exactness figures of a marked file against the file it was marked from, both read by OCCT.

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>

#include "knotmark/brep.h"
#include "step/occt_reader.h"

namespace knotmark::test {

/// The exactness figures of `out` against the file it was marked from, both read again by OCCT
/// (as step.Corpus checks them: the reader rebuilds some pcurves, so area and volume go by the
/// integrator's noise, and the boundary figure, which reads those pcurves, is not asked). A file
/// without pcurves (cornetta) is projected anew by the reader, whose approximation moves area and
/// volume far more (step.Corpus's reader slack): there `with_properties` is false and the
/// in-memory check, which the splice reproduces bit for bit, stands for them.
inline void expect_exact(const std::filesystem::path& in, const std::filesystem::path& out, bool with_properties = true) {
  auto cover = step::read_step(in);
  auto stego = step::read_step(out);
  ASSERT_TRUE(cover && stego);
  auto check = check_mark(cover->shape, stego->shape);
  ASSERT_TRUE(check) << check.error().message;
  const MarkCheck& c = *check;
  EXPECT_TRUE(c.valid_before && c.valid_after) << c.summary();
  EXPECT_EQ(c.faces_before, c.faces_after) << c.summary();
  EXPECT_EQ(c.edges_before, c.edges_after) << c.summary();
  EXPECT_LE(c.max_eval_deviation_rel, 1e-12) << c.summary();
  EXPECT_LE(c.max_projection_deviation_rel, 1e-12) << c.summary();
  EXPECT_EQ(c.primitives_unmatched, 0u) << c.summary();
  if (!with_properties) return;
  EXPECT_LE(c.area_drift_rel, std::max(1e-10, 2 * c.area_noise_rel)) << c.summary();
  EXPECT_LE(c.volume_drift_rel, std::max(1e-10, 2 * c.volume_noise_rel)) << c.summary();
}

}  // namespace knotmark::test
