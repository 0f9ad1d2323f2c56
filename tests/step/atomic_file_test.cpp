#include "step/atomic_file.h"

#include <gtest/gtest.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <fstream>
#include <random>

#include "step/part21.h"
#include "support/temp_dir.h"

namespace knotmark::step {
namespace {

namespace fs = std::filesystem;

class AtomicFile : public ::testing::Test {
 protected:
  test_support::TempDir temp_{"knotmark-atomic-"};
  std::string read(const fs::path& p) { return *read_bytes(p); }
  void write_plain(const fs::path& p, const std::string& s) { std::ofstream(p, std::ios::binary) << s; }
  std::size_t entries() { return static_cast<std::size_t>(std::distance(fs::directory_iterator(dir_), fs::directory_iterator())); }
  const fs::path dir_ = temp_.path();
};

TEST_F(AtomicFile, WritesANewFileAndLeavesNoTemporary) {
  const auto target = dir_ / "out.stp";
  ASSERT_TRUE(write_file_atomically(target, "ISO-10303-21;\n"));
  EXPECT_EQ(read(target), "ISO-10303-21;\n");
  EXPECT_EQ(entries(), 1u);
  // Replacing an existing STEP output that is not the input is allowed.
  ASSERT_TRUE(write_file_atomically(target, "second\n", {dir_ / "in.stp", false, {}}));
  EXPECT_EQ(read(target), "second\n");
  EXPECT_EQ(entries(), 1u);
}

TEST_F(AtomicFile, RefusesOutputEqualToInputUnlessAsked) {
  const auto input = dir_ / "in.stp";
  write_plain(input, "original");
  for (const auto& spelling : {input, dir_ / "." / "in.stp"}) {
    auto refused = write_file_atomically(spelling, "marked", {input, false, {}});
    ASSERT_FALSE(refused);
    EXPECT_EQ(refused.error().code, Errc::invalid_argument);
    EXPECT_NE(refused.error().message.find("is the input"), std::string::npos);
    EXPECT_EQ(read(input), "original");
  }
  fs::create_symlink(input, dir_ / "link.stp");
  EXPECT_FALSE(write_file_atomically(dir_ / "link.stp", "marked", {input, false, {}}));
  EXPECT_EQ(read(input), "original");
  ASSERT_TRUE(write_file_atomically(input, "marked", {input, true, {}}));
  EXPECT_EQ(read(input), "marked");
  EXPECT_EQ(entries(), 2u);  // in.stp and link.stp, no temporary
}

TEST_F(AtomicFile, TheInputIsNeverTouched) {
  const auto input = dir_ / "in.stp";
  write_plain(input, "original");
  const auto before = fs::last_write_time(input);
  ASSERT_TRUE(write_file_atomically(dir_ / "out.stp", "marked", {input, false, {}}));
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
    EXPECT_EQ(denied.error().code, Errc::write_failed);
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

TEST_F(AtomicFile, NeverReplacesAProtectedFileOrAnythingThatIsNotStep) {
  // Given a key file, a registry and a manifest beside the output folder's STEP files
  write_plain(dir_ / "owner.key", "KNOTMARK-KEY secret");
  write_plain(dir_ / "marks.db", std::string("SQLite format 3\0", 16));
  write_plain(dir_ / "rows.csv", "input,output,message\n");
  fs::create_symlink(dir_ / "owner.key", dir_ / "key-link.stp");
  const AtomicWriteOptions options{dir_ / "in.stp", false, {{dir_ / "owner.key", "key file"}}};
  // When an output names one of them, under any spelling, Then it is refused and left as it was
  for (const fs::path& target : {dir_ / "owner.key", dir_ / "." / "owner.key", dir_ / "key-link.stp",
                                 dir_ / "marks.db", dir_ / "rows.csv"}) {
    const std::string before = read(target);
    auto refused = write_file_atomically(target, "ISO-10303-21;", options);
    ASSERT_FALSE(refused) << target;
    EXPECT_EQ(refused.error().code, Errc::invalid_argument) << target;
    EXPECT_EQ(read(target), before) << target;
  }
  auto key = write_file_atomically(dir_ / "owner.key", "x", options);
  ASSERT_FALSE(key);
  EXPECT_NE(key.error().message.find("key file"), std::string::npos) << key.error().message;
  EXPECT_EQ(entries(), 4u);  // no temporary left
  // An empty file (a placeholder) and a STEP file (an earlier output) may be replaced.
  write_plain(dir_ / "empty.stp", "");
  write_plain(dir_ / "old.stp", "\xEF\xBB\xBF  ISO-10303-21;\nHEADER;");
  EXPECT_TRUE(write_file_atomically(dir_ / "empty.stp", "ISO-10303-21;", options));
  EXPECT_TRUE(write_file_atomically(dir_ / "old.stp", "ISO-10303-21;", options));
}

TEST_F(AtomicFile, RefusesFifosAndDevicesWithoutOpeningThem) {
  // Given a FIFO nobody reads (opening it for writing would block forever)
  const auto fifo = dir_ / "pipe.stp";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  // When it or a device is named as the output, Then both are refused and stay what they were
  for (const fs::path& target : {fifo, fs::path("/dev/null")}) {
    auto refused = write_file_atomically(target, "ISO-10303-21;");
    ASSERT_FALSE(refused) << target;
    EXPECT_EQ(refused.error().code, Errc::invalid_argument);
  }
  EXPECT_TRUE(fs::is_fifo(fifo));
  EXPECT_TRUE(fs::is_character_file("/dev/null"));
  EXPECT_EQ(entries(), 1u);
}

TEST_F(AtomicFile, TheLongestLegalNameWorks) {
  const std::string name = std::string(251, 'n') + ".stp";  // 255 bytes, NAME_MAX
  ASSERT_TRUE(write_file_atomically(dir_ / name, "ISO-10303-21;"));
  EXPECT_EQ(read(dir_ / name), "ISO-10303-21;");
  EXPECT_EQ(entries(), 1u);
}

TEST_F(AtomicFile, TheOutputIsNeverMoreReadableThanTheInput) {
  // Given a private input (0600) and an umask that would allow 0644
  const auto input = dir_ / "in.stp";
  write_plain(input, "ISO-10303-21;");
  fs::permissions(input, fs::perms::owner_read | fs::perms::owner_write);
  const mode_t old_mask = ::umask(022);
  auto mode_of = [](const fs::path& p) {
    struct stat st {};
    ::stat(p.c_str(), &st);
    return st.st_mode & 0777;
  };
  // When it is marked, Then the output is private too
  EXPECT_TRUE(write_file_atomically(dir_ / "private.stp", "x", {input, false, {}}));
  EXPECT_EQ(mode_of(dir_ / "private.stp"), 0600u);
  // And an ordinary input gives the umask's mode, never executable bits
  fs::permissions(input, fs::perms(0755));
  EXPECT_TRUE(write_file_atomically(dir_ / "public.stp", "x", {input, false, {}}));
  EXPECT_EQ(mode_of(dir_ / "public.stp"), 0644u);
  ::umask(077);
  EXPECT_TRUE(write_file_atomically(dir_ / "masked.stp", "x", {input, false, {}}));
  EXPECT_EQ(mode_of(dir_ / "masked.stp"), 0600u);
  // A read-only original (a vault's) gives a copy its owner can write, as readable as it
  ::umask(022);
  fs::permissions(input, fs::perms(0444));
  EXPECT_TRUE(write_file_atomically(dir_ / "from-vault.stp", "x", {input, false, {}}));
  EXPECT_EQ(mode_of(dir_ / "from-vault.stp"), 0644u);
  fs::permissions(input, fs::perms(0440));
  EXPECT_TRUE(write_file_atomically(dir_ / "from-group.stp", "x", {input, false, {}}));
  EXPECT_EQ(mode_of(dir_ / "from-group.stp"), 0640u);
  ::umask(old_mask);
}

TEST_F(AtomicFile, TemporariesOfKilledWritersAreRemovedOthersKept) {
  // Given the temporary of a process that no longer runs and one of a process that does
  const pid_t child = ::fork();
  if (child == 0) ::_exit(0);
  ASSERT_GT(child, 0);
  ::waitpid(child, nullptr, 0);
  auto temporary_of = [&](pid_t pid) {
    std::string ours = scratch_path(dir_, "abcdef").filename().string();
    const std::string pid_text = std::to_string(::getpid());
    return dir_ / ours.replace(ours.rfind(pid_text), pid_text.size(), std::to_string(pid));
  };
  const fs::path dead = temporary_of(child), alive = temporary_of(::getppid());
  write_plain(dead, "half");
  write_plain(alive, "half");
  // When an output is written into the folder, Then only the dead writer's temporary is gone
  ASSERT_TRUE(write_file_atomically(dir_ / "out.stp", "x"));
  EXPECT_FALSE(fs::exists(dead));
  EXPECT_TRUE(fs::exists(alive));
}

}  // namespace
}  // namespace knotmark::step
