// The registry: records round-trip exactly, covers are found by their primitives, and several
// processes can write at once.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <random>

#include <SQLiteCpp/SQLiteCpp.h>
#include <nlohmann/json.hpp>

#include "knotmark/registry.h"
#include "support/temp_dir.h"

namespace knotmark {
namespace {

namespace fs = std::filesystem;

Fingerprint fingerprint_of(int n) {
  Fingerprint f{};
  for (std::size_t i = 0; i < 4; ++i) f[i] = static_cast<std::uint8_t>(unsigned(n) >> (8 * i));
  for (std::size_t i = 4; i < f.size(); ++i) f[i] = static_cast<std::uint8_t>(i);
  return f;
}

// A record with awkward doubles, so that exactness is tested, not assumed.
CoverRecord sample_record(int first_fingerprint, int primitives) {
  CoverRecord record;
  record.model_size = 123.456789012345678;
  for (int i = 0; i < primitives; ++i) {
    PrimitiveRecord p;
    p.fingerprint = fingerprint_of(first_fingerprint + i);
    p.kind = i % 2 ? PrimitiveKind::curve : PrimitiveKind::surface;
    p.orientation = static_cast<std::uint8_t>(i % 8);
    p.u = {3, {-15.8, -14.1 + 1e-13 * i, -13.7}, {4, 1, 4}};
    p.v = {2, {0.0, 1.0 / 3.0, 1.0}, {3, 2, 3}};
    p.weights = {5, 5, std::vector<double>(25, 0.1 + i)};
    p.sample_poles = {{1.0 / 7.0, -2e-300, 3.0e300}};
    record.primitives.push_back(p);
    record.slots.push_back({SlotKind::surface_u, std::size_t(i)});
  }
  return record;
}

class RegistryTest : public ::testing::Test {
 protected:
  test_support::TempDir temp_{"knotmark-registry-"};
  const fs::path dir_ = temp_.path();
};

TEST(RecordCbor, RoundTripIsExact) {
  const CoverRecord record = sample_record(1, 4);
  auto back = deserialize_record(serialize(record));
  ASSERT_TRUE(back) << back.error().message;
  ASSERT_EQ(back->primitives.size(), record.primitives.size());
  EXPECT_EQ(back->model_size, record.model_size);
  for (std::size_t i = 0; i < record.primitives.size(); ++i) {
    const auto& a = record.primitives[i];
    const auto& b = back->primitives[i];
    EXPECT_EQ(a.fingerprint, b.fingerprint);
    EXPECT_EQ(a.kind, b.kind);
    EXPECT_EQ(a.orientation, b.orientation);
    EXPECT_EQ(a.u.knots, b.u.knots);
    EXPECT_EQ(a.u.mults, b.u.mults);
    EXPECT_EQ(a.v.degree, b.v.degree);
    EXPECT_EQ(a.weights.w, b.weights.w);
    EXPECT_EQ(a.sample_poles, b.sample_poles);
  }
  ASSERT_EQ(back->slots.size(), record.slots.size());
}

TEST(RecordCbor, TheSettingsRoundTrip) {
  // Given a record made with settings other than the defaults
  CoverRecord record = sample_record(1, 2);
  record.settings = {6, 0.002, 0.02, 96, 0.1};
  // When it is written and read back, Then the settings are those it was made with
  auto back = deserialize_record(serialize(record));
  ASSERT_TRUE(back) << back.error().message;
  EXPECT_EQ(back->settings, record.settings);
}

// The record's CBOR rewritten as an older format: `format` set, the settings left out.
std::vector<std::uint8_t> as_format(const CoverRecord& record, int format) {
  nlohmann::json doc = nlohmann::json::from_cbor(serialize(record));
  EXPECT_EQ(doc.at("format").get<int>(), 4);
  doc["format"] = format;
  doc.erase("settings");
  return nlohmann::json::to_cbor(doc);
}

TEST(RecordCbor, OlderFormatsLoadWithTheDefaultSettingsTheyWereMadeWith) {
  CoverRecord record = sample_record(1, 2);
  record.settings = {6, 0.002, 0.02, 96, 0.1};
  for (int format : {1, 2, 3}) {
    auto back = deserialize_record(as_format(record, format));
    ASSERT_TRUE(back) << "format " << format << ": " << back.error().message;
    EXPECT_EQ(back->settings, (MarkSettings{8, 0.001, 0.01, 64, 0.25})) << "format " << format;
    EXPECT_EQ(back->slots.size(), record.slots.size());
  }
}

TEST(RecordCbor, AFormat4RecordWithoutValidSettingsIsAParseError) {
  nlohmann::json doc = nlohmann::json::from_cbor(serialize(sample_record(1, 2)));
  doc.erase("settings");
  auto missing = deserialize_record(nlohmann::json::to_cbor(doc));
  ASSERT_FALSE(missing);
  EXPECT_EQ(missing.error().code, Errc::parse_error);
  doc["settings"] = {0, 0.001, 0.01, 64, 0.25};  // 0 bits per slot
  auto invalid = deserialize_record(nlohmann::json::to_cbor(doc));
  ASSERT_FALSE(invalid);
  EXPECT_EQ(invalid.error().code, Errc::parse_error);
}

TEST(RecordCbor, DamagedBytesAreAParseError) {
  std::vector<std::uint8_t> bytes = serialize(sample_record(1, 2));
  bytes.resize(bytes.size() / 2);
  auto back = deserialize_record(bytes);
  ASSERT_FALSE(back);
  EXPECT_EQ(back.error().code, Errc::parse_error);
}

TEST_F(RegistryTest, CoversAreStoredOnceAndFoundByTheirPrimitives) {
  auto registry = Registry::open(dir_ / "r.db");
  ASSERT_TRUE(registry) << registry.error().message;
  auto a = registry->add_cover(fingerprint_of(1000), "a.step", "aa", sample_record(0, 10));
  auto b = registry->add_cover(fingerprint_of(2000), "b.step", "bb", sample_record(8, 10));
  auto again = registry->add_cover(fingerprint_of(1000), "a.step", "aa", sample_record(0, 10));
  ASSERT_TRUE(a && b && again);
  EXPECT_EQ(*a, *again);
  EXPECT_NE(*a, *b);

  // A suspect holding primitives 0..6 shares 7 with cover a and none with b (b starts at 8).
  std::vector<Fingerprint> suspect;
  for (int i = 0; i < 7; ++i) suspect.push_back(fingerprint_of(i));
  auto matches = registry->find_covers(suspect);
  ASSERT_TRUE(matches);
  ASSERT_EQ(matches->size(), 1u);
  EXPECT_EQ(matches->front().cover_id, *a);
  EXPECT_EQ(matches->front().shared_primitives, 7u);
  EXPECT_EQ(matches->front().cover_primitives, 10u);

  auto entry = registry->cover(*b);
  ASSERT_TRUE(entry);
  EXPECT_EQ(entry->source_name, "b.step");
  EXPECT_EQ(entry->record.primitives.size(), 10u);
  EXPECT_FALSE(registry->cover(9999));
}

TEST_F(RegistryTest, MarksAreListedPerCoverAndKey) {
  auto registry = Registry::open(dir_ / "r.db");
  ASSERT_TRUE(registry);
  auto cover = registry->add_cover(fingerprint_of(1), "a.step", "aa", sample_record(0, 2));
  ASSERT_TRUE(cover);
  for (const char* who : {"alice", "bob"})
    ASSERT_TRUE(registry->add_mark({0, *cover, "key1", who, {1, 2, 3}, "out.step", std::string("h-") + who, {}}));
  ASSERT_TRUE(registry->add_mark({0, *cover, "key2", "carol", {4}, "out.step", "h-carol", {}}));
  auto marks = registry->marks(*cover, "key1");
  ASSERT_TRUE(marks);
  ASSERT_EQ(marks->size(), 2u);
  EXPECT_EQ(marks->front().recipient, "bob");  // newest first
  EXPECT_EQ(marks->back().payload, (std::vector<std::uint8_t>{1, 2, 3}));
  EXPECT_FALSE(marks->front().created.empty());
  EXPECT_TRUE(*registry->has_output("h-carol"));
  EXPECT_FALSE(*registry->has_output("h-dave"));
}

TEST_F(RegistryTest, SeveralProcessesWriteAtOnce) {
  const fs::path db = dir_ / "r.db";
  {
    auto registry = Registry::open(db);
    ASSERT_TRUE(registry);
    ASSERT_TRUE(registry->add_cover(fingerprint_of(1), "a.step", "aa", sample_record(0, 2)));
  }
  constexpr int workers = 4, marks_each = 40;
  std::vector<pid_t> children;
  for (int w = 0; w < workers; ++w) {
    const pid_t pid = ::fork();
    ASSERT_GE(pid, 0);
    if (pid == 0) {
      auto registry = Registry::open(db);
      int failures = registry ? 0 : 1;
      for (int i = 0; registry && i < marks_each; ++i) {
        auto cover = registry->add_cover(fingerprint_of(-1 - w * 1000 - i), "c", "h", sample_record(w * 1000 + i, 1));
        auto mark = cover ? registry->add_mark({0, *cover, "k", "r", {std::uint8_t(i)}, "o", "o", {}})
                          : Result<std::int64_t>(Unexpected(cover.error()));
        failures += !mark;
        if (!mark) fprintf(stderr, "worker %d: %s\n", w, mark.error().message.c_str());
      }
      ::_exit(failures == 0 ? 0 : 1);
    }
    children.push_back(pid);
  }
  for (pid_t pid : children) {
    int status = 0;
    ::waitpid(pid, &status, 0);
    EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0);
  }
  auto registry = Registry::open(db);
  ASSERT_TRUE(registry);
  std::size_t total = 0;
  for (int w = 0; w < workers; ++w)
    for (int i = 0; i < marks_each; ++i) {
      auto matches = registry->find_covers(std::vector<Fingerprint>{fingerprint_of(w * 1000 + i)}, 1);
      ASSERT_TRUE(matches);
      if (!matches->empty()) total += registry->marks(matches->front().cover_id, "k")->size();
    }
  EXPECT_EQ(total, std::size_t(workers * marks_each));
}

TEST_F(RegistryTest, AnUnwritableLocationIsAnIoError) {
  auto registry = Registry::open(dir_ / "no" / "such" / "dir" / "r.db");
  ASSERT_FALSE(registry);
  EXPECT_EQ(registry.error().code, Errc::io_error);
}

TEST_F(RegistryTest, ALookupOfAMissingRegistryCreatesNothing) {
  const auto path = dir_ / "typo.db";
  auto registry = Registry::open_existing(path);
  ASSERT_FALSE(registry);
  EXPECT_EQ(registry.error().code, Errc::io_error);
  EXPECT_NE(registry.error().message.find("no such registry"), std::string::npos) << registry.error().message;
  EXPECT_FALSE(fs::exists(path));
}

TEST_F(RegistryTest, ALookupFindsWhatWasStored) {
  const auto path = dir_ / "r.db";
  {
    auto registry = Registry::open(path);
    ASSERT_TRUE(registry);
    ASSERT_TRUE(registry->add_cover(fingerprint_of(1000), "a.step", "aa", sample_record(0, 3)));
  }
  auto registry = Registry::open_existing(path);
  ASSERT_TRUE(registry) << registry.error().message;
  auto matches = registry->find_covers(std::vector<Fingerprint>{fingerprint_of(1)});
  ASSERT_TRUE(matches);
  ASSERT_EQ(matches->size(), 1u);
  EXPECT_EQ(registry->cover(matches->front().cover_id)->source_name, "a.step");
}

TEST_F(RegistryTest, ALookupOfAFileThatIsNoRegistryIsAnIoError) {
  const auto path = dir_ / "part.step";
  std::ofstream(path) << "ISO-10303-21;\nHEADER;\nENDSEC;\n";
  auto registry = Registry::open_existing(path);
  ASSERT_FALSE(registry);
  EXPECT_EQ(registry.error().code, Errc::io_error);
}

std::string bytes_of(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), {}};
}

TEST_F(RegistryTest, PendingMarksAreEvidenceUntilConfirmedOrTakenBack) {
  auto registry = Registry::open(dir_ / "r.db");
  ASSERT_TRUE(registry);
  auto cover = registry->add_cover(fingerprint_of(1), "a.step", "aa", sample_record(0, 2));
  ASSERT_TRUE(cover);
  MarkEntry entry{0, *cover, "key1", "alice", {1}, "a-alice.step", "h-alice", {}, true};
  auto pending = registry->add_mark(entry);
  entry.recipient = "bob";
  entry.output_hash = "h-bob";
  auto unpublished = registry->add_mark(entry);
  ASSERT_TRUE(pending && unpublished);
  // A pending mark is listed (its copy may exist) and flagged as such
  auto marks = registry->marks(*cover, "key1");
  ASSERT_TRUE(marks);
  ASSERT_EQ(marks->size(), 2u);
  EXPECT_TRUE(marks->front().pending && marks->back().pending);
  EXPECT_TRUE(*registry->has_output("h-alice"));
  // Confirmed once; taken back only while pending
  ASSERT_TRUE(registry->confirm_mark(*pending));
  EXPECT_FALSE(registry->confirm_mark(*pending));
  EXPECT_FALSE(registry->remove_pending_mark(*pending));
  ASSERT_TRUE(registry->remove_pending_mark(*unpublished));
  marks = registry->marks(*cover, "key1");
  ASSERT_EQ(marks->size(), 1u);
  EXPECT_EQ(marks->front().recipient, "alice");
  EXPECT_FALSE(marks->front().pending);
}

TEST_F(RegistryTest, ANewerSchemaOrAnotherDatabaseIsRefusedAndLeftUntouched) {
  const fs::path future = dir_ / "future.db", other = dir_ / "other.db";
  {
    SQLite::Database db(future.string(), SQLite::OPEN_READWRITE | SQLite::OPEN_CREATE);
    db.exec("CREATE TABLE covers (id INTEGER PRIMARY KEY); PRAGMA user_version = 999");
    SQLite::Database db2(other.string(), SQLite::OPEN_READWRITE | SQLite::OPEN_CREATE);
    db2.exec("CREATE TABLE invoices (id INTEGER PRIMARY KEY, total REAL); INSERT INTO invoices VALUES (1, 9.5)");
  }
  for (const fs::path& path : {future, other}) {
    const std::string before = bytes_of(path);
    for (bool existing : {false, true}) {
      auto registry = existing ? Registry::open_existing(path) : Registry::open(path);
      ASSERT_FALSE(registry) << path;
      EXPECT_EQ(registry.error().code, Errc::io_error);
    }
    EXPECT_EQ(bytes_of(path), before) << path;
    EXPECT_FALSE(fs::exists(path.string() + "-wal"));
  }
  auto refused = Registry::open(future);
  EXPECT_NE(refused.error().message.find("999"), std::string::npos) << refused.error().message;
}

TEST_F(RegistryTest, ARegistryFromBeforeMarkStatesIsMigratedWithItsMarks) {
  // Given a registry whose marks table has no state column (schema version 0)
  const fs::path path = dir_ / "old.db";
  {
    auto registry = Registry::open(path);
    ASSERT_TRUE(registry);
    auto cover = registry->add_cover(fingerprint_of(1), "a.step", "aa", sample_record(0, 2));
    ASSERT_TRUE(cover && registry->add_mark({0, *cover, "key1", "alice", {1}, "o.step", "h", {}}));
  }
  {
    SQLite::Database db(path.string(), SQLite::OPEN_READWRITE);
    db.exec("ALTER TABLE marks DROP COLUMN state; PRAGMA user_version = 0");
  }
  // When it is opened, Then its marks read as issued and new ones can be pending
  auto registry = Registry::open(path);
  ASSERT_TRUE(registry) << registry.error().message;
  auto marks = registry->marks(1, "key1");
  ASSERT_TRUE(marks && marks->size() == 1u);
  EXPECT_FALSE(marks->front().pending);
  EXPECT_TRUE(registry->add_mark({0, 1, "key1", "bob", {2}, "p.step", "h2", {}, true}));
}

TEST_F(RegistryTest, NoMarkIsRecordedAgainstADamagedOrDifferentCoverRecord) {
  auto registry = Registry::open(dir_ / "r.db");
  ASSERT_TRUE(registry);
  const CoverRecord record = sample_record(0, 3);
  ASSERT_TRUE(registry->add_cover(fingerprint_of(1), "a.step", "aa", record));
  // A cover recorded with another slot table (other bits or offset range) is refused
  CoverRecord other = record;
  other.slots.pop_back();
  auto differs = registry->add_cover(fingerprint_of(1), "a.step", "aa", other);
  ASSERT_FALSE(differs);
  EXPECT_EQ(differs.error().code, Errc::invalid_argument);
  // A cover recorded with other settings is refused, even with the same slot table
  CoverRecord other_settings = record;
  other_settings.settings.mac_bits = 96;
  auto settings_differ = registry->add_cover(fingerprint_of(1), "a.step", "aa", other_settings);
  ASSERT_FALSE(settings_differ);
  EXPECT_EQ(settings_differ.error().code, Errc::invalid_argument);
  EXPECT_NE(settings_differ.error().message.find("other settings"), std::string::npos);
  // Another minimum redundancy reads the same: accepted, as the same record is
  CoverRecord more_redundant = record;
  more_redundant.settings.min_redundancy = 0.5;
  EXPECT_TRUE(registry->add_cover(fingerprint_of(1), "a.step", "aa", more_redundant));
  EXPECT_TRUE(registry->add_cover(fingerprint_of(1), "a.step", "aa", record));
  // A stored record damaged on disk is refused, the damage named
  {
    SQLite::Database db((dir_ / "r.db").string(), SQLite::OPEN_READWRITE);
    db.exec("UPDATE covers SET record = x'deadbeef'");
  }
  auto damaged = registry->add_cover(fingerprint_of(1), "a.step", "aa", record);
  ASSERT_FALSE(damaged);
  EXPECT_EQ(damaged.error().code, Errc::parse_error);
  EXPECT_NE(damaged.error().message.find("damaged"), std::string::npos);
}

}  // namespace
}  // namespace knotmark
