#pragma once
// A test suite that works on the generated sample model (knotmark-sample-model, whose path is the
// compile definition KNOTMARK_SAMPLE_MODEL): one folder of its own under the temp directory, made
// with the sample in it before the suite's first test and removed after its last.

#include <gtest/gtest.h>
#include <unistd.h>

#include <array>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <random>
#include <span>
#include <string>

#include "knotmark/key.h"

namespace knotmark::test {

/// A key drawn from `seed` (tests print the seed, so that a failure can be re-run).
inline SecretKey seeded_key(std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::array<std::uint8_t, SecretKey::size> bytes{};
  for (auto& b : bytes) b = std::uint8_t(rng() & 0xFFu);
  return SecretKey(std::span<const std::uint8_t, SecretKey::size>(bytes));
}

/// Derive as `class X : public SampleSuite<X>` and give X `static constexpr const char* prefix`
/// (the folder's name before the process id).
template <class Suite>
class SampleSuite : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new std::filesystem::path(std::filesystem::temp_directory_path() /
                                     (std::string(Suite::prefix) + std::to_string(::getpid())));
    std::filesystem::create_directories(*dir_);
    const std::string command = std::string("'") + KNOTMARK_SAMPLE_MODEL + "' '" + sample().string() + "' > /dev/null";
    ASSERT_EQ(std::system(command.c_str()), 0);
  }
  static void TearDownTestSuite() {
    std::filesystem::remove_all(*dir_);
    delete dir_;
    dir_ = nullptr;
  }
  static const std::filesystem::path& folder() { return *dir_; }
  static std::filesystem::path sample() { return *dir_ / "duct.step"; }
  static std::filesystem::path path(const std::string& name) { return *dir_ / name; }

 private:
  static inline std::filesystem::path* dir_ = nullptr;
};

}  // namespace knotmark::test
