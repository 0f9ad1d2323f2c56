#pragma once
// Shared by the app tests: the exactness check of a marked file against its original, and the
// one-pole edit that the verify tests use as a genuine modification.

#include <cstdint>
#include <filesystem>
#include <string>

namespace knotmark::testing {

/// The marked file read with plain OCCT is the original's shape to the exactness bounds: every
/// surface and curve by evaluation and by projection within 1e-12 of the model size, the same
/// topology, validity and tolerances, and area and volume within 1e-10 or, where OCCT's adaptive
/// integrator cannot resolve that, within twice its own noise on the cover (docs/pipeline.md).
/// The pcurve boundary figure is not asked for here: on re-read OCCT recomputes the pcurves on
/// planes from the (reparameterized) 3D curves by approximation. Edge and vertex tolerances may
/// rise by at most `tolerance_raise` (a real file's re-read recomputes some: docs/pipeline.md,
/// "Known limits"). Adds gtest failures.
void expect_same_shape(const std::filesystem::path& original, const std::filesystem::path& marked,
                       double tolerance_raise = 0.0);

/// One control point of the B-spline surface #surface (the middle one of its list) moved by
/// `distance` along x, through a new CARTESIAN_POINT so that no other user of the old one moves.
/// Throws std::runtime_error when #surface has no control points.
std::string move_one_pole(std::string text, std::uint64_t surface, double distance);

}  // namespace knotmark::testing
