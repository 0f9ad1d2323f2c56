#pragma once
// A fresh folder under the system temp directory for one test or suite, removed with the object.

#include <unistd.h>

#include <filesystem>
#include <random>
#include <string>
#include <system_error>

namespace knotmark::test_support {

class TempDir {
 public:
  /// Creates <temp>/<prefix><process id>-<random number>.
  explicit TempDir(const std::string& prefix = "knotmark-test-")
      : path_(std::filesystem::temp_directory_path() /
              (prefix + std::to_string(::getpid()) + "-" + std::to_string(std::random_device{}()))) {
    std::filesystem::create_directories(path_);
  }
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;

  const std::filesystem::path& path() const noexcept { return path_; }
  std::filesystem::path operator/(const std::string& name) const { return path_ / name; }

 private:
  std::filesystem::path path_;
};

}  // namespace knotmark::test_support
