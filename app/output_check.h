#pragma once
// Which batch rows must not write their output: a batch refuses them all before it starts.

#include <filesystem>
#include <string>
#include <vector>

#include "knotmark/knotmark.h"
#include "manifest.h"

namespace knotmark::app {

struct Refusal {
  std::size_t row = 0;
  std::string why;  ///< names the output and what it would replace
};

/// Every row whose output is a protected file, the input of any row, the output of an earlier
/// row, or (with a non-empty `output_dir`) not inside `output_dir`. Paths are compared after
/// resolving `..` and symbolic links, and existing files by identity (hard links too).
std::vector<Refusal> refused_outputs(const std::vector<ManifestRow>& rows, const std::vector<ProtectedFile>& files,
                                     const std::filesystem::path& output_dir);

}  // namespace knotmark::app
