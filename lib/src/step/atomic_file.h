#pragma once
// Atomic output: the bytes go to a temporary file in the target's folder, are flushed and
// fsync'ed, then renamed over the target, so a reader sees the old file or the whole new one and
// a failure leaves no output. No OCCT header.

#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "knotmark/knotmark.h"
#include "knotmark/result.h"

namespace knotmark::step {

struct AtomicWriteOptions {
  /// The input the output was made from; writing onto it is refused unless replace_input is set.
  /// The output is never more readable than the input: it gets the umask's mode without the read
  /// bits that the input (or the file it replaces) lacks.
  std::filesystem::path input;
  /// Replace the input in place (still through the same temporary file and rename).
  bool replace_input = false;
  /// Files the output must never replace, under any spelling or link (key, registry, manifest).
  std::vector<ProtectedFile> protected_files;
};

/// Whether `target` may receive an output: not empty, not a directory, FIFO or device, not the
/// input (unless replace_input), not a protected file, and if it exists, empty or a STEP file
/// (so a key, a registry or any other data is never overwritten by mistake). Opens nothing for
/// writing. Errors: invalid_argument (each refusal, naming the file).
[[nodiscard]] Result<void> check_output_target(const std::filesystem::path& target, const AtomicWriteOptions& options);

/// Writes `bytes` to `target` atomically after check_output_target. The input file is never
/// opened for writing. Temporary files that a killed knotmark left in the target's folder are
/// removed first. Errors: invalid_argument (check_output_target), io_error (the folder is
/// missing), write_failed (not writable, disk full, rename failed); on any error the temporary
/// file is removed and `target` is untouched.
[[nodiscard]] Result<void> write_file_atomically(const std::filesystem::path& target, std::string_view bytes,
                                                 const AtomicWriteOptions& options = {});

/// A scratch file name in `folder` for work that is not the output itself (the XDE writer's
/// file), named so that a later write into the folder removes it if this process is killed.
std::filesystem::path scratch_path(const std::filesystem::path& folder, std::string_view suffix);

}  // namespace knotmark::step
