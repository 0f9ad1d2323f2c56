#pragma once
// A test suite that works on the generated sample model (knotmark-sample-model, whose path is the
// compile definition KNOTMARK_SAMPLE_MODEL): one folder of its own under the temp directory, made
// with the sample in it before the suite's first test and removed after its last.

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <string>

#include "support/seeded_key.h"
#include "support/temp_dir.h"

namespace knotmark::test {

using test_support::seeded_key;

/// Derive as `class X : public SampleSuite<X>` and give X `static constexpr const char* prefix`
/// (the folder's name before the process id).
template <class Suite>
class SampleSuite : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new test_support::TempDir(Suite::prefix);
    const std::string command = std::string("'") + KNOTMARK_SAMPLE_MODEL + "' '" + sample().string() + "' > /dev/null";
    ASSERT_EQ(std::system(command.c_str()), 0);
  }
  static void TearDownTestSuite() {
    delete dir_;
    dir_ = nullptr;
  }
  static const std::filesystem::path& folder() { return dir_->path(); }
  static std::filesystem::path sample() { return *dir_ / "duct.step"; }
  static std::filesystem::path path(const std::string& name) { return *dir_ / name; }

 private:
  static inline test_support::TempDir* dir_ = nullptr;
};

}  // namespace knotmark::test
