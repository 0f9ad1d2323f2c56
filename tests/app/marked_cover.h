#pragma once
// The mark fixture of the app tests: one cover marked by the knotmark program with a fresh key
// into the test's own registry, in the test's own folder, for verify to be run against.

#include <gtest/gtest.h>

#include <filesystem>
#include <string>
#include <vector>

#include "knotmark/knotmark.h"
#include "run.h"

namespace knotmark::testing {

class MarkedCover : public ::testing::Test {
 protected:
  /// Makes a key, embeds `message` into `cover_file` with the registry (and `options`, e.g.
  /// --recipient) and reads the cover. False if a step fails or the record has no face prints.
  bool mark_cover(const std::filesystem::path& cover_file, const std::string& message,
                  const std::vector<std::string>& options = {}) {
    cover_file_ = cover_file;
    key_ = (dir_ / "owner.key").string();
    if (knotmark({"keygen", "-o", key_}).code != 0) return false;
    std::vector<std::string> args = {"embed", cover_file.string(), "-o", marked().string(), "--key", key_,
                                     "--message", message, "--registry", db().string()};
    args.insert(args.end(), options.begin(), options.end());
    const Ran embed = knotmark(args);
    EXPECT_EQ(embed.code, 0) << embed.err;
    auto cover = read_cover(cover_file);
    EXPECT_TRUE(cover) << (cover ? "" : cover.error().message);
    if (embed.code != 0 || !cover || !cover->record.faces) return false;
    cover_ = *cover;
    return true;
  }
  std::filesystem::path marked() const { return dir_ / "marked.step"; }
  std::filesystem::path db() const { return dir_ / "marks.db"; }

  TempDir dir_;
  std::filesystem::path cover_file_;
  std::string key_;
  Cover cover_;
};

}  // namespace knotmark::testing
