// Wet paper (embed_file): when the exactness check fails on some faces, the primitives that
// changed them are left unmarked, the decoder reads their slots as erasures, and the file is
// marked again; too many such slots refuse the embed with nothing written. A test hook of the
// check (brep::set_check_fault_for_testing) forces the failure on a chosen face of the generated
// sample; on the corpus, real keys on files where some keys used to fail.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <iostream>
#include <random>
#include <unistd.h>

#include "exactness.h"
#include "sample_suite.h"
#include "support/seed.h"
#include "support/temp_dir.h"
#include "brep/embed_model.h"
#include "knotmark/brep.h"
#include "knotmark/knotmark.h"
#include "step/occt_reader.h"

namespace knotmark {
namespace {

namespace fs = std::filesystem;

const std::string message = "wet paper";
std::vector<std::uint8_t> payload() { return {message.begin(), message.end()}; }

/// Extracts from `out` against `cover` and returns how many slots read "unchanged".
std::size_t expect_message_back(const fs::path& out, const Cover& cover, const SecretKey& key) {
  auto suspect = Suspect::read(out);
  EXPECT_TRUE(suspect) << suspect.error().message;
  if (!suspect) return 0;
  auto extraction = extract(*suspect, cover, key);
  EXPECT_TRUE(extraction) << extraction.error().message;
  if (!extraction) return 0;
  EXPECT_EQ(extraction->decoded.payload, payload());
  std::size_t unchanged = 0;
  for (const SlotEvidence& e : extraction->evidence) unchanged += e.erasure == "unchanged";
  return unchanged;
}

class WetPaper : public test::SampleSuite<WetPaper> {
 public:
  static constexpr const char* prefix = "knotmark-wet-";

 protected:
  void TearDown() override { brep::set_check_fault_for_testing({}); }
};

TEST_F(WetPaper, AFaceThatFailsWhenMarkedKeepsItsPrimitivesUnmarked) {
  const std::uint64_t seed = std::random_device{}();
  SCOPED_TRACE("key seed " + std::to_string(seed));
  const SecretKey key = test::seeded_key(seed);
  // The first changed face the check sees fails, in every attempt where it is still changed.
  int chosen = 0, asked = 0;
  brep::set_check_fault_for_testing([&](int face) {
    ++asked;
    if (chosen == 0) chosen = face;
    return face == chosen;
  });
  const fs::path out = path("one-face.step");
  auto summary = embed_file(sample(), out, payload(), key, {});
  ASSERT_TRUE(summary) << summary.error().message;
  brep::set_check_fault_for_testing({});
  ASSERT_GT(chosen, 0);
  EXPECT_GE(summary->slots_unmarked, 1u);
  EXPECT_LT(summary->slots_unmarked, summary->slots);
  ASSERT_EQ(summary->unmarked_reasons.size(), 1u);
  EXPECT_NE(summary->unmarked_reasons[0].find("face " + std::to_string(chosen) + " invalid when marked (test fault)"),
            std::string::npos)
      << summary->unmarked_reasons[0];
  EXPECT_TRUE(summary->check.passed) << summary->check.summary;
  // The unmarked slots count against the code: the summary's robustness is what is left.
  auto full = robustness(summary->slots, payload().size(), {});
  ASSERT_TRUE(full);
  EXPECT_EQ(summary->robustness.erasures_survived, full->erasures_survived - summary->slots_unmarked);
  std::cout << "key seed " << seed << ": face " << chosen << " forced invalid, " << summary->slots_unmarked << " of "
            << summary->slots << " slots left unmarked (" << summary->unmarked_reasons[0] << ")\n";

  ASSERT_TRUE(fs::exists(out));
  EXPECT_GE(expect_message_back(out, summary->cover, key), summary->slots_unmarked);
  test::expect_exact(sample(), out);
}

TEST_F(WetPaper, TooManyFailingSlotsRefuseWithNothingWritten) {
  const std::uint64_t seed = std::random_device{}();
  SCOPED_TRACE("key seed " + std::to_string(seed));
  brep::set_check_fault_for_testing([](int) { return true; });  // every changed face fails
  const fs::path out = path("every-face.step");
  auto summary = embed_file(sample(), out, payload(), test::seeded_key(seed), {});
  ASSERT_FALSE(summary);
  EXPECT_EQ(summary.error().code, Errc::low_redundancy) << summary.error().message;
  EXPECT_NE(summary.error().message.find("left unmarked"), std::string::npos) << summary.error().message;
  EXPECT_FALSE(fs::exists(out));
  for (const auto& entry : fs::directory_iterator(folder()))  // no probe or temporary file either
    EXPECT_EQ(entry.path().filename().string().rfind(".knotmark", 0), std::string::npos) << entry.path();
}

TEST_F(WetPaper, WithoutFailuresNothingIsLeftUnmarked) {
  const std::uint64_t seed = std::random_device{}();
  SCOPED_TRACE("key seed " + std::to_string(seed));
  const SecretKey key = test::seeded_key(seed);
  const fs::path out = path("plain.step");
  auto summary = embed_file(sample(), out, payload(), key, {});
  ASSERT_TRUE(summary) << summary.error().message;
  EXPECT_EQ(summary->slots_unmarked, 0u);
  EXPECT_TRUE(summary->unmarked_reasons.empty());
  auto full = robustness(summary->slots, payload().size(), {});
  ASSERT_TRUE(full);
  EXPECT_EQ(summary->robustness.erasures_survived, full->erasures_survived);
}

// Real files on which some keys failed the check (koch: BRepCheck on a face; cornetta: an area
// drift above the integrator's noise): each key either marks, and the message comes back, or
// refuses with a reason and no output.
class WetPaperCorpus : public ::testing::TestWithParam<const char*> {};

TEST_P(WetPaperCorpus, EveryKeyMarksOrRefusesClearly) {
  const fs::path in = fs::path(KNOTMARK_CORPUS_DIR) / GetParam();
  if (!fs::exists(in)) GTEST_SKIP() << in << " is absent";
  const test_support::TempDir temp("knotmark-wet-corpus-");
  const fs::path& dir = temp.path();
  constexpr int keys = 5;
  // KNOTMARK_SEED repeats a run (the seeds are printed).
  const std::uint64_t first_seed = test_support::seed_or_environment(std::random_device{}());
  int marked = 0, marked_first_time = 0;
  for (int k = 0; k < keys; ++k) {
    const std::uint64_t seed = first_seed + std::uint64_t(k);
    SCOPED_TRACE("key seed " + std::to_string(seed));
    const SecretKey key = test::seeded_key(seed);
    const fs::path out = dir / ("marked-" + std::to_string(k) + ".step");
    MarkOptions options;
    options.verify_reread = true;
    auto summary = embed_file(in, out, payload(), key, options);
    std::cout << GetParam() << " key seed " << seed << ": ";
    if (summary) {
      ++marked;
      marked_first_time += summary->slots_unmarked == 0;
      std::cout << "marked, " << summary->slots_unmarked << " of " << summary->slots << " slots unmarked";
      for (const std::string& r : summary->unmarked_reasons) std::cout << " [" << r << "]";
      std::cout << '\n';
      EXPECT_TRUE(summary->reread_verified);
      expect_message_back(out, summary->cover, key);
    } else {
      std::cout << "refused: " << summary.error().message << '\n';
      EXPECT_FALSE(fs::exists(out));
      EXPECT_FALSE(summary.error().message.empty());
    }
  }
  std::cout << GetParam() << ": " << marked << " of " << keys << " keys marked (" << marked_first_time
            << " at the first attempt, as before wet paper)\n";
}

INSTANTIATE_TEST_SUITE_P(Files, WetPaperCorpus,
                         ::testing::Values("koch__Leader_Shoulder_To_Elbow.STEP", "occt__bug27693_cornetta-step.stp"));

}  // namespace
}  // namespace knotmark
