// Embed's re-read of its own output (mark_attempt.cpp mark_once): OCCT's read of STEP text from
// memory gives the shape a read of the file gives, and the embed's output does not depend on
// whether the re-read ran beside the check (KNOTMARK_THREADS=2) or after it (KNOTMARK_THREADS=1).
#include <gtest/gtest.h>

#include <BinTools.hxx>
#include <TopAbs_ShapeEnum.hxx>
#include <TopExp.hxx>
#include <TopTools_IndexedMapOfShape.hxx>

#include <cctype>
#include <cstdlib>
#include <iostream>
#include <optional>
#include <random>
#include <sstream>
#include <unistd.h>

#include "sample_suite.h"
#include "knotmark/knotmark.h"
#include "step/occt_reader.h"
#include "step/part21.h"

namespace knotmark {
namespace {

namespace fs = std::filesystem;

/// Every sub-shape, the sharing and every double of a shape, as bytes (binary BRep).
std::string shape_bytes(const TopoDS_Shape& shape) {
  std::ostringstream out(std::ios::out | std::ios::binary);
  BinTools::Write(shape, out, Standard_False, Standard_False, BinTools_FormatVersion_CURRENT);
  return out.str();
}

int count(const TopoDS_Shape& shape, TopAbs_ShapeEnum kind) {
  TopTools_IndexedMapOfShape map;
  TopExp::MapShapes(shape, kind, map);
  return map.Extent();
}

/// Given a STEP file, When it is read from the file and from its bytes in memory, Then both
/// reads give the same shape (same sub-shapes, same doubles), the same entity maps and header.
void expect_same_read(const fs::path& path) {
  auto bytes = step::read_bytes(path);
  ASSERT_TRUE(bytes) << bytes.error().message;
  auto from_file = step::read_step(path);
  auto from_memory = step::read_step_text(*bytes, path.string());
  ASSERT_TRUE(from_file) << from_file.error().message;
  ASSERT_TRUE(from_memory) << from_memory.error().message;
  for (TopAbs_ShapeEnum kind : {TopAbs_SOLID, TopAbs_SHELL, TopAbs_FACE, TopAbs_WIRE, TopAbs_EDGE, TopAbs_VERTEX})
    EXPECT_EQ(count(from_file->shape, kind), count(from_memory->shape, kind)) << "shape kind " << int(kind);
  EXPECT_GT(count(from_file->shape, TopAbs_FACE), 0);
  EXPECT_TRUE(shape_bytes(from_file->shape) == shape_bytes(from_memory->shape)) << "the two reads differ";
  EXPECT_EQ(from_file->face_surface_id.Extent(), from_memory->face_surface_id.Extent());
  EXPECT_EQ(from_file->edge_curve_id.Extent(), from_memory->edge_curve_id.Extent());
  EXPECT_EQ(from_file->info.schema, from_memory->info.schema);
  EXPECT_EQ(from_file->info.length_unit, from_memory->info.length_unit);
  EXPECT_EQ(from_file->info.roots, from_memory->info.roots);
}

/// Sets KNOTMARK_THREADS while alive and restores what was there before.
class ThreadCap {
 public:
  explicit ThreadCap(const char* value) {
    if (const char* old = std::getenv("KNOTMARK_THREADS")) old_ = old;
    ::setenv("KNOTMARK_THREADS", value, 1);
  }
  ~ThreadCap() {
    if (old_) ::setenv("KNOTMARK_THREADS", old_->c_str(), 1);
    else ::unsetenv("KNOTMARK_THREADS");
  }

 private:
  std::optional<std::string> old_;
};

class Reread : public test::SampleSuite<Reread> {
 public:
  static constexpr const char* prefix = "knotmark-reread-";

 protected:
  /// Given a file and a key, When it is embedded once with the re-read beside the check and once
  /// after it, Then the two outputs are byte-identical, with identical summaries, and no scratch
  /// file is left beside them.
  static void expect_same_embed(const fs::path& in, const std::string& name, bool verify_reread) {
    const std::uint64_t seed = std::random_device{}();
    SCOPED_TRACE("key seed " + std::to_string(seed));
    const SecretKey key = test::seeded_key(seed);
    const std::string message = "overlap";
    const std::vector<std::uint8_t> payload(message.begin(), message.end());
    MarkOptions options;
    options.verify_reread = verify_reread;
    options.accept_low_redundancy = true;
    const fs::path sequential = path(name + "-1.step"), overlapped = path(name + "-2.step");
    Result<EmbedSummary> one = fail(Errc::internal, "not run"), two = fail(Errc::internal, "not run");
    {
      const ThreadCap cap("1");
      one = embed_file(in, sequential, payload, key, options);
    }
    {
      const ThreadCap cap("2");
      two = embed_file(in, overlapped, payload, key, options);
    }
    ASSERT_EQ(bool(one), bool(two)) << (one ? two.error().message : one.error().message);
    if (!one) {
      EXPECT_EQ(one.error().message, two.error().message);
      EXPECT_FALSE(fs::exists(sequential) || fs::exists(overlapped));
      return;
    }
    auto a = step::read_bytes(sequential), b = step::read_bytes(overlapped);
    ASSERT_TRUE(a && b);
    EXPECT_TRUE(*a == *b) << "the outputs differ";
    EXPECT_EQ(one->output_hash, two->output_hash);
    EXPECT_EQ(one->slots_unmarked, two->slots_unmarked);
    EXPECT_EQ(one->unmarked_reasons, two->unmarked_reasons);
    EXPECT_EQ(one->check.summary, two->check.summary);
    EXPECT_EQ(one->reread_verified, verify_reread);
    EXPECT_EQ(two->reread_verified, verify_reread);
    for (const auto& entry : fs::directory_iterator(folder()))
      EXPECT_NE(entry.path().filename().string().rfind(".knotmark-", 0), 0u) << "left behind: " << entry.path();
    expect_same_read(sequential);
    std::cout << in.filename().string() << ", key seed " << seed << ": " << one->slots << " slots, "
              << one->slots_unmarked << " unmarked, outputs identical\n";
  }
};

TEST_F(Reread, FromMemoryIsTheFilesRead) { expect_same_read(sample()); }

TEST_F(Reread, MarkedTextFromMemoryIsTheFilesRead) {
  // The text embed re-reads: rational surfaces and degree-2q pcurves, as OCCT's healing sees them.
  const std::string message = "reread";
  auto summary = embed_file(sample(), path("marked.step"), std::vector<std::uint8_t>(message.begin(), message.end()),
                            test::seeded_key(7), {});
  ASSERT_TRUE(summary) << summary.error().message;
  expect_same_read(path("marked.step"));
}

TEST_F(Reread, EmptyTextIsAParseError) {
  auto read = step::read_step_text("", "nothing");
  ASSERT_FALSE(read);
  EXPECT_EQ(read.error().code, Errc::parse_error);
  auto garbage = step::read_step_text("ISO-10303-21;\nthis is no STEP\n", "garbage");
  EXPECT_FALSE(garbage);
}

TEST_F(Reread, OverlappedAndSequentialEmbedsAreIdentical) { expect_same_embed(sample(), "duct", false); }

TEST_F(Reread, OverlappedAndSequentialEmbedsAreIdenticalWithVerify) { expect_same_embed(sample(), "duct-verify", true); }

// The two corpus files on which OCCT's read of the marked text heals some marked faces otherwise
// than the cover's (the re-read blames them, and the wet-paper loop marks again without them).
class RereadCorpus : public Reread, public ::testing::WithParamInterface<const char*> {};

TEST_P(RereadCorpus, FromMemoryIsTheFilesRead) {
  const fs::path in = fs::path(KNOTMARK_CORPUS_DIR) / GetParam();
  if (!fs::exists(in)) GTEST_SKIP() << in << " is absent";
  expect_same_read(in);
}

TEST_P(RereadCorpus, OverlappedAndSequentialEmbedsAreIdentical) {
  const fs::path in = fs::path(KNOTMARK_CORPUS_DIR) / GetParam();
  if (!fs::exists(in)) GTEST_SKIP() << in << " is absent";
  expect_same_embed(in, fs::path(GetParam()).stem().string(), true);
}

INSTANTIATE_TEST_SUITE_P(Healed, RereadCorpus, ::testing::Values("occt__ec_turbine-A.stp", "occt__r0901_ec.stp"),
                         [](const auto& param_info) {
                           std::string name = fs::path(param_info.param).stem().string();
                           for (char& c : name)
                             if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
                           return name;
                         });

}  // namespace
}  // namespace knotmark
