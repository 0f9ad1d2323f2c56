#include "step/atomic_file.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <fstream>
#include <random>

#include "step/part21.h"

namespace knotmark::step {
namespace {

namespace fs = std::filesystem;

class AtomicFile : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("knotmark-atomic-" + std::to_string(::getpid()) + "-" +
                                        std::to_string(std::random_device{}()));
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string read(const fs::path& p) { return *read_bytes(p); }
  void write_plain(const fs::path& p, const std::string& s) { std::ofstream(p, std::ios::binary) << s; }
  std::size_t entries() { return static_cast<std::size_t>(std::distance(fs::directory_iterator(dir_), fs::directory_iterator())); }
  fs::path dir_;
};

TEST_F(AtomicFile, WritesANewFileAndLeavesNoTemporary) {
  const auto target = dir_ / "out.stp";
  ASSERT_TRUE(write_file_atomically(target, "hello\n"));
  EXPECT_EQ(read(target), "hello\n");
  EXPECT_EQ(entries(), 1u);
  // Replacing an existing output that is not the input is allowed.
  ASSERT_TRUE(write_file_atomically(target, "second\n", {dir_ / "in.stp", false}));
  EXPECT_EQ(read(target), "second\n");
  EXPECT_EQ(entries(), 1u);
}

TEST_F(AtomicFile, RefusesOutputEqualToInputUnlessAsked) {
  const auto input = dir_ / "in.stp";
  write_plain(input, "original");
  for (const auto& spelling : {input, dir_ / "." / "in.stp"}) {
    auto refused = write_file_atomically(spelling, "marked", {input, false});
    ASSERT_FALSE(refused);
    EXPECT_EQ(refused.error().code, Errc::invalid_argument);
    EXPECT_NE(refused.error().message.find("is the input"), std::string::npos);
    EXPECT_EQ(read(input), "original");
  }
  fs::create_symlink(input, dir_ / "link.stp");
  EXPECT_FALSE(write_file_atomically(dir_ / "link.stp", "marked", {input, false}));
  EXPECT_EQ(read(input), "original");
  ASSERT_TRUE(write_file_atomically(input, "marked", {input, true}));
  EXPECT_EQ(read(input), "marked");
  EXPECT_EQ(entries(), 2u);  // in.stp and link.stp, no temporary
}

TEST_F(AtomicFile, TheInputIsNeverTouched) {
  const auto input = dir_ / "in.stp";
  write_plain(input, "original");
  const auto before = fs::last_write_time(input);
  ASSERT_TRUE(write_file_atomically(dir_ / "out.stp", "marked", {input, false}));
  EXPECT_EQ(read(input), "original");
  EXPECT_EQ(fs::last_write_time(input), before);
  EXPECT_EQ(read(dir_ / "out.stp"), "marked");
}

TEST_F(AtomicFile, NoOutputOnFailure) {
  auto missing = write_file_atomically(dir_ / "no" / "such" / "out.stp", "x");
  ASSERT_FALSE(missing);
  EXPECT_EQ(missing.error().code, Errc::io_error);
  EXPECT_FALSE(fs::exists(dir_ / "no"));
  auto directory = write_file_atomically(dir_, "x");
  ASSERT_FALSE(directory);
  EXPECT_EQ(directory.error().code, Errc::invalid_argument);
  if (::geteuid() != 0) {  // root ignores folder permissions
    const auto locked = dir_ / "locked";
    fs::create_directory(locked);
    fs::permissions(locked, fs::perms::owner_read | fs::perms::owner_exec);
    auto denied = write_file_atomically(locked / "out.stp", "x");
    fs::permissions(locked, fs::perms::owner_all);
    ASSERT_FALSE(denied);
    EXPECT_EQ(denied.error().code, Errc::io_error);
    EXPECT_TRUE(fs::is_empty(locked));
    fs::remove(locked);  // entries() below counts what the failed writes left
  }
  // A path through a plain file: no temporary can be made, the file stays as it was.
  write_plain(dir_ / "plain", "x");
  auto not_folder = write_file_atomically(dir_ / "plain" / "out.stp", "x");
  ASSERT_FALSE(not_folder);
  EXPECT_EQ(read(dir_ / "plain"), "x");
  EXPECT_EQ(entries(), 1u);
}

}  // namespace
}  // namespace knotmark::step
