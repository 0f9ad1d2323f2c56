#pragma once
// The checks every STEP text passes before OCCT's reader sees it: what OCCT 7.6 crashes on, runs
// for minutes on or silently drops a face for is refused here, with the entity's #id. No OCCT
// header: it is fuzzed on its own (docs/step-text.md, "Checks before OCCT").

#include <filesystem>

#include "knotmark/result.h"
#include "step/part21.h"

namespace knotmark::step {

/// What a file is read as. A cover must hold only B-spline data that OCCT builds as written (a
/// dropped face would be marked silently); a suspect may be damaged, its dropped faces are lost
/// slots like any other damage.
enum class InputUse { cover, suspect };

/// Largest coordinate, knot or weight magnitude accepted. The corpus reaches 1.7e5; beyond 1e9
/// doubles no longer resolve OCCT's Precision::Confusion (1e-7), and near 1e300 OCCT's healing
/// runs for tens of seconds before it fails. 1e12 leaves room for units up to kilometres.
inline constexpr double max_magnitude = 1e12;

/// Checks a scanned file: no reference cycle; the references OCCT follows without a null check
/// (B-spline control points, VERTEX_POINT's point) name an instance of the expected type; point
/// coordinates, knots and weights finite and within max_magnitude; and for a cover every B-spline
/// entity with explicit knots well formed (degrees 1-25, knots increasing, multiplicities and
/// counts that agree, positive weights). Errors: parse_error naming the #id and what is wrong.
[[nodiscard]] Result<void> check_input(const Part21File& file, InputUse use);

/// read_bytes, scan and check_input of one file; messages start with the path. Errors: io_error
/// (read_bytes), parse_error.
[[nodiscard]] Result<Part21File> scan_input(const std::filesystem::path& path, InputUse use);

}  // namespace knotmark::step
