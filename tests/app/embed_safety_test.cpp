// What embed must never do, whatever it is asked: replace a key, a registry or any file that is
// not STEP, publish a copy without its registry record, widen a private part's permissions, or
// report success for a mark nobody could read.
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <sys/stat.h>

#include <fstream>

#include <SQLiteCpp/SQLiteCpp.h>

#include "run.h"
#include "shape_edits.h"

namespace knotmark::testing {
namespace {

namespace fs = std::filesystem;

class EmbedSafety : public ::testing::Test {
 protected:
  void SetUp() override {
    key_ = (dir_ / "owner.key").string();
    ASSERT_EQ(knotmark({"keygen", "-o", key_}).code, 0);
  }
  Ran embed(const fs::path& out, std::vector<std::string> more = {}, const std::string& recipient = "ACME") {
    std::vector<std::string> args = {"embed", sample_model().string(), "-o", out.string(), "--key", key_,
                                     "--message", "lot 7", "--recipient", recipient};
    args.insert(args.end(), more.begin(), more.end());
    return knotmark(args);
  }
  /// Entries of the test folder whose name starts with a dot (temporaries).
  std::size_t hidden_entries() const {
    std::size_t n = 0;
    for (const auto& e : fs::directory_iterator(dir_.path())) n += e.path().filename().string().starts_with(".");
    return n;
  }
  TempDir dir_;
  std::string key_;
};

TEST_F(EmbedSafety, AnOutputNamingTheKeyOrTheRegistryIsRefusedAndBothKeepWorking) {
  const fs::path db = dir_ / "marks.db", first = dir_ / "first.step";
  ASSERT_EQ(embed(first, {"--registry", db.string()}).code, 0);
  const std::string key_bytes = read_text(key_);
  // When -o names the key (also without a registry) or the registry, Then exit 1, both intact
  for (const auto& [out, more] : std::vector<std::pair<fs::path, std::vector<std::string>>>{
           {key_, {}}, {key_, {"--registry", db.string()}}, {db, {"--registry", db.string()}}, {db, {}},
           {fs::path(db.string() + "-wal"), {"--registry", db.string()}}}) {
    if (!fs::exists(out)) continue;
    const Ran r = embed(out, more);
    EXPECT_EQ(r.code, 1) << out << ": " << r.err;
    const bool says_why = r.err.find("never overwritten") != std::string::npos ||
                          r.err.find("not a STEP file") != std::string::npos;
    EXPECT_TRUE(says_why) << r.err;
  }
  EXPECT_EQ(read_text(key_), key_bytes);
  const Ran again = knotmark({"extract", first.string(), "--registry", db.string(), "--key", key_, "--json"});
  ASSERT_EQ(again.code, 0) << again.err;
  EXPECT_EQ(nlohmann::json::parse(again.out)["recipient"], "ACME");
  EXPECT_EQ(hidden_entries(), 0u);
}

TEST_F(EmbedSafety, ARegistryThatCannotRecordTheMarkLeavesNoCopy) {
  // Given a registry that refuses every new mark (as a full disk would)
  const fs::path db = dir_ / "marks.db", out = dir_ / "copy.step";
  ASSERT_EQ(embed(dir_ / "first.step", {"--registry", db.string()}).code, 0);
  SQLite::Database(db.string(), SQLite::OPEN_READWRITE)
      .exec("CREATE TRIGGER full BEFORE INSERT ON marks BEGIN SELECT RAISE(ABORT, 'database or disk is full'); END");
  // When a copy is marked into it, Then the write failure's exit code and no copy at all
  const Ran r = embed(out, {"--registry", db.string()});
  EXPECT_EQ(r.code, 7) << r.err;
  EXPECT_NE(r.err.find("disk is full"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(out));
  EXPECT_EQ(hidden_entries(), 0u);
}

TEST_F(EmbedSafety, ACopyWhoseConfirmationFailedIsStillRecordedAsPending) {
  // Given a registry that records marks but cannot confirm them
  const fs::path db = dir_ / "marks.db", out = dir_ / "copy.step";
  ASSERT_EQ(embed(dir_ / "first.step", {"--registry", db.string()}).code, 0);
  SQLite::Database(db.string(), SQLite::OPEN_READWRITE)
      .exec("CREATE TRIGGER stuck BEFORE UPDATE ON marks BEGIN SELECT RAISE(ABORT, 'disk I/O error'); END");
  // When a copy is marked, Then exit 7, the copy exists, and the registry names its recipient
  const Ran r = embed(out, {"--registry", db.string()}, "Beta Ltd");
  EXPECT_EQ(r.code, 7) << r.err;
  EXPECT_NE(r.err.find("pending"), std::string::npos) << r.err;
  ASSERT_TRUE(fs::exists(out));
  expect_same_shape(sample_model(), out);
  const Ran found = knotmark({"extract", out.string(), "--registry", db.string(), "--key", key_, "--json"});
  ASSERT_EQ(found.code, 0) << found.err;
  EXPECT_EQ(nlohmann::json::parse(found.out)["recipient"], "Beta Ltd");
}

TEST_F(EmbedSafety, FifosDevicesAndOtherFilesAreNeverReplaced) {
  const fs::path fifo = dir_ / "pipe.step", notes = dir_ / "notes.txt";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  { std::ofstream(notes) << "not a model\n"; }
  for (const fs::path& out : {fifo, fs::path("/dev/null"), notes}) {
    const Ran r = embed(out);
    EXPECT_EQ(r.code, 1) << out << ": " << r.err;
  }
  EXPECT_TRUE(fs::is_fifo(fifo));
  EXPECT_EQ(read_text(notes), "not a model\n");
}

TEST_F(EmbedSafety, APrivateInputGivesAPrivateCopy) {
  const fs::path in = dir_ / "private.step", out = dir_ / "copy.step";
  fs::copy_file(sample_model(), in);
  fs::permissions(in, fs::perms::owner_read | fs::perms::owner_write);
  const Ran r = knotmark({"embed", in.string(), "-o", out.string(), "--key", key_, "--message", "x"});
  ASSERT_EQ(r.code, 0) << r.err;
  struct stat st {};
  ASSERT_EQ(::stat(out.c_str(), &st), 0);
  EXPECT_EQ(st.st_mode & 0777, 0600u);
  expect_same_shape(in, out);
}

TEST_F(EmbedSafety, AnUnreadableOffsetRangeIsRefusedBeforeAnyWork) {
  const fs::path out = dir_ / "copy.step";
  const Ran r = embed(out, {"--offset-range", "1e-300,2e-300"});
  EXPECT_EQ(r.code, 1) << r.err;
  EXPECT_NE(r.err.find("too narrow"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(out));
}

TEST_F(EmbedSafety, ADamagedCoverRecordAcceptsNoNewMark) {
  const fs::path db = dir_ / "marks.db", out = dir_ / "copy.step";
  ASSERT_EQ(embed(dir_ / "first.step", {"--registry", db.string()}).code, 0);
  SQLite::Database(db.string(), SQLite::OPEN_READWRITE).exec("UPDATE covers SET record = x'a1'");
  const Ran r = embed(out, {"--registry", db.string()});
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_NE(r.err.find("damaged"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(out));
}

}  // namespace
}  // namespace knotmark::testing
