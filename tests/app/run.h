#pragma once
// Running the knotmark program in tests: command line in, exit code and output back.

#include <filesystem>
#include <string>
#include <vector>

#include "support/temp_dir.h"

namespace knotmark::testing {

struct Ran {
  int code = -1;
  std::string out, err;
};

/// Runs KNOTMARK_CLI with `args` (each passed as one argument, no shell).
Ran knotmark(const std::vector<std::string>& args);
/// Runs any program the same way.
Ran program(const std::string& path, const std::vector<std::string>& args);

/// Starts KNOTMARK_CLI in a process group of its own (its workers included), output discarded.
int spawn_knotmark(const std::vector<std::string>& args);
/// Kills a spawned process group with SIGKILL and reaps its leader.
void kill_group(int pid);

using test_support::TempDir;

/// The generated sample model (written once per test binary into the temp dir).
const std::filesystem::path& sample_model();
std::filesystem::path corpus_dir();
std::string read_text(const std::filesystem::path& path);

}  // namespace knotmark::testing
