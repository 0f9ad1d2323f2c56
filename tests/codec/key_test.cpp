// Keys, key files, passphrase salts and the cover fingerprint.

#include "knotmark/key.h"

#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "knotmark/codec.h"
#include "test_support.h"
#include "support/temp_dir.h"

namespace knotmark {
namespace {

namespace fs = std::filesystem;

class KeyFile : public ::testing::Test {
 protected:
  test_support::TempDir temp_{"knotmark-key-test-"};

  void write_bytes(const fs::path& path, const std::string& bytes) {
    std::ofstream(path, std::ios::binary) << bytes;
  }
  std::size_t files_in_dir() const {
    return static_cast<std::size_t>(std::distance(fs::directory_iterator(dir_), fs::directory_iterator()));
  }

  const fs::path dir_ = temp_.path();
};

TEST_F(KeyFile, RoundTripsWithMode0600AndNoTemporaryLeft) {
  const SecretKey key = generate_key();
  const fs::path path = dir_ / "k.key";
  ASSERT_TRUE(write_key_file(path, key));
  struct stat info {};
  ASSERT_EQ(::stat(path.c_str(), &info), 0);
  EXPECT_EQ(info.st_mode & 0777, 0600u);
  EXPECT_EQ(fs::file_size(path), 44u);
  EXPECT_EQ(files_in_dir(), 1u);
  auto read = read_key_file(path);
  ASSERT_TRUE(read) << read.error().message;
  EXPECT_TRUE(*read == key);
}

TEST_F(KeyFile, RefusesToOverwriteUnlessAsked) {
  const fs::path path = dir_ / "k.key";
  const SecretKey first = generate_key();
  const SecretKey second = generate_key();
  ASSERT_TRUE(write_key_file(path, first));
  auto again = write_key_file(path, second);
  ASSERT_FALSE(again);
  EXPECT_EQ(again.error().code, Errc::io_error);
  EXPECT_NE(again.error().message.find("exists"), std::string::npos) << again.error().message;
  EXPECT_TRUE(*read_key_file(path) == first);
  ASSERT_TRUE(write_key_file(path, second, /*overwrite=*/true));
  EXPECT_TRUE(*read_key_file(path) == second);
  EXPECT_EQ(files_in_dir(), 1u);
}

TEST_F(KeyFile, MissingFileIsAClearError) {
  auto read = read_key_file(dir_ / "absent.key");
  ASSERT_FALSE(read);
  EXPECT_EQ(read.error().code, Errc::io_error);
  EXPECT_NE(read.error().message.find("does not exist"), std::string::npos) << read.error().message;
}

TEST_F(KeyFile, DirectoryIsAClearError) {
  auto read = read_key_file(dir_);
  ASSERT_FALSE(read);
  EXPECT_EQ(read.error().code, Errc::io_error);
  EXPECT_NE(read.error().message.find("is a directory"), std::string::npos) << read.error().message;
}

TEST_F(KeyFile, WrongSizeIsAParseError) {
  for (const std::size_t size : {0u, 32u, 43u, 45u, 1000u}) {
    const fs::path path = dir_ / ("size" + std::to_string(size));
    write_bytes(path, std::string(size, 'x'));
    auto read = read_key_file(path);
    ASSERT_FALSE(read) << size;
    EXPECT_EQ(read.error().code, Errc::parse_error);
    EXPECT_NE(read.error().message.find("has " + std::to_string(size) + " bytes"), std::string::npos)
        << read.error().message;
  }
}

TEST_F(KeyFile, WrongMagicVersionOrKindIsAParseError) {
  const fs::path path = dir_ / "k.key";
  ASSERT_TRUE(write_key_file(path, generate_key()));
  std::string bytes;
  {
    std::ifstream in(path, std::ios::binary);
    bytes.assign(std::istreambuf_iterator<char>(in), {});
  }
  ASSERT_EQ(bytes.size(), 44u);
  auto corrupted = [&](std::size_t at, char value, const std::string& expected) {
    std::string copy = bytes;
    copy[at] = value;
    const fs::path bad = dir_ / ("bad" + std::to_string(at));
    write_bytes(bad, copy);
    auto read = read_key_file(bad);
    ASSERT_FALSE(read);
    EXPECT_EQ(read.error().code, Errc::parse_error);
    EXPECT_NE(read.error().message.find(expected), std::string::npos) << read.error().message;
  };
  corrupted(0, 'k', "does not start with KNOTMARK");
  corrupted(8, 2, "format version 2");
  corrupted(9, 7, "not a key file");
  corrupted(10, 1, "reserved");
}

TEST_F(KeyFile, NonRegularFileIsAnIoError) {
  auto read = read_key_file("/dev/null");
  ASSERT_FALSE(read);
  EXPECT_EQ(read.error().code, Errc::io_error);
  EXPECT_NE(read.error().message.find("not a regular file"), std::string::npos) << read.error().message;
}

TEST_F(KeyFile, UnreadableFileIsAnIoError) {
  if (::geteuid() == 0) GTEST_SKIP() << "root reads any file: permissions cannot make one unreadable";
  const fs::path path = dir_ / "k.key";
  ASSERT_TRUE(write_key_file(path, generate_key()));
  fs::permissions(path, fs::perms::none);
  auto read = read_key_file(path);
  ASSERT_FALSE(read);
  EXPECT_EQ(read.error().code, Errc::io_error);
}

TEST_F(KeyFile, WritingIntoAMissingFolderIsAnIoError) {
  auto written = write_key_file(dir_ / "no" / "such" / "k.key", generate_key());
  ASSERT_FALSE(written);
  EXPECT_EQ(written.error().code, Errc::io_error);
}

TEST_F(KeyFile, SaltFileRoundTripsAndIsNotAKeyFile) {
  const PassphraseSalt salt = generate_salt(PassphraseStrength::interactive);
  const fs::path path = dir_ / "p.salt";
  ASSERT_TRUE(write_salt_file(path, salt));
  auto read = read_salt_file(path);
  ASSERT_TRUE(read) << read.error().message;
  EXPECT_EQ(read->salt, salt.salt);
  EXPECT_EQ(read->opslimit, salt.opslimit);
  EXPECT_EQ(read->memlimit, salt.memlimit);
  auto as_key = read_key_file(path);
  ASSERT_FALSE(as_key);
  EXPECT_EQ(as_key.error().code, Errc::parse_error);
  EXPECT_NE(as_key.error().message.find("salt"), std::string::npos) << as_key.error().message;
  const fs::path key_path = dir_ / "k.key";
  ASSERT_TRUE(write_key_file(key_path, generate_key()));
  EXPECT_FALSE(read_salt_file(key_path));
}

TEST(Key, GeneratedKeysDifferAndIdsNameThem) {
  const SecretKey a = generate_key();
  const SecretKey b = generate_key();
  EXPECT_FALSE(a == b);
  const std::string id = key_id(a);
  EXPECT_EQ(id.size(), 16u);
  EXPECT_EQ(id.find_first_not_of("0123456789abcdef"), std::string::npos);
  EXPECT_EQ(key_id(SecretKey(a)), id);
  EXPECT_NE(key_id(b), id);
  // The id is not a piece of the key.
  std::string key_hex;
  for (const auto byte : a.bytes()) {
    static constexpr char digits[] = "0123456789abcdef";
    key_hex += digits[byte >> 4];
    key_hex += digits[byte & 15];
  }
  EXPECT_EQ(key_hex.find(id), std::string::npos);
}

TEST(Key, MovedFromKeyIsWiped) {
  SecretKey a = generate_key();
  const SecretKey copy = a;
  SecretKey b = std::move(a);
  EXPECT_TRUE(b == copy);
  EXPECT_TRUE(std::all_of(a.bytes().begin(), a.bytes().end(), [](std::uint8_t v) { return v == 0; }));  // NOLINT: checked on purpose
}

/// Argon2id at its smallest cost, so that the tests stay fast; the presets are for real use.
PassphraseSalt cheap_salt(std::uint8_t fill) {
  PassphraseSalt salt;
  salt.salt.fill(fill);
  salt.opslimit = 1;
  salt.memlimit = 64 * 1024;
  return salt;
}

TEST(Key, PassphraseDerivationIsDeterministicAndSaltedAndChecksLimits) {
  const auto k1 = derive_key("correct horse battery staple", cheap_salt(1));
  ASSERT_TRUE(k1) << k1.error().message;
  const auto again = derive_key("correct horse battery staple", cheap_salt(1));
  ASSERT_TRUE(again);
  EXPECT_TRUE(*k1 == *again);
  EXPECT_FALSE(*derive_key("correct horse battery staplf", cheap_salt(1)) == *k1);
  EXPECT_FALSE(*derive_key("correct horse battery staple", cheap_salt(2)) == *k1);
  PassphraseSalt bad = cheap_salt(1);
  bad.opslimit = 0;
  auto refused = derive_key("x", bad);
  ASSERT_FALSE(refused);
  EXPECT_EQ(refused.error().code, Errc::invalid_argument);
  const PassphraseSalt preset = generate_salt(PassphraseStrength::interactive);
  EXPECT_NE(preset.salt, generate_salt(PassphraseStrength::interactive).salt);
  EXPECT_GT(generate_salt(PassphraseStrength::moderate).memlimit, preset.memlimit);
}

TEST(CoverFingerprint, IndependentOfOrderSensitiveToContentAndRepeats) {
  KNOTMARK_SEED_TRACE();
  auto rng = testing::test_rng();
  std::vector<std::array<std::uint8_t, 32>> primitives(20);
  for (auto& p : primitives) p = testing::random_cover(rng);
  const CoverFingerprint cover = cover_fingerprint(primitives);
  auto shuffled = primitives;
  std::shuffle(shuffled.begin(), shuffled.end(), rng);
  EXPECT_EQ(cover_fingerprint(shuffled), cover);
  auto changed = primitives;
  changed[7][0] ^= 0x80;
  EXPECT_NE(cover_fingerprint(changed), cover);
  auto repeated = primitives;
  repeated.push_back(primitives[3]);
  EXPECT_NE(cover_fingerprint(repeated), cover);
  auto fewer = primitives;
  fewer.pop_back();
  EXPECT_NE(cover_fingerprint(fewer), cover);
}

}  // namespace
}  // namespace knotmark
