// The file functions of the library (what an OCCT application calls) refuse text that would crash
// OCCT's reader, with parse_error and the entity's #id, as the program does: inspect_file,
// read_cover, embed_file, Suspect::read and OCCT's read itself (step::read_step).
#include <gtest/gtest.h>

#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "knotmark/knotmark.h"
#include "sample_suite.h"
#include "step/occt_reader.h"

namespace knotmark {
namespace {

class HostileInput : public test::SampleSuite<HostileInput> {
 public:
  static constexpr const char* prefix = "knotmark-hostile-";

 protected:
  /// The sample with its first `from` replaced by `to`, written to `name`.
  static std::filesystem::path edited(const std::string& name, const std::string& from, const std::string& to) {
    std::ifstream in(sample(), std::ios::binary);
    std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    const auto at = text.find(from);
    EXPECT_NE(at, std::string::npos) << from;
    if (at != std::string::npos) text.replace(at, from.size(), to);
    std::ofstream(path(name), std::ios::binary) << text;
    return path(name);
  }
};

void expect_parse_error(const Error& e, const std::string& words) {
  EXPECT_EQ(e.code, Errc::parse_error) << e.message;
  EXPECT_NE(e.message.find(words), std::string::npos) << e.message;
}

TEST_F(HostileInput, EveryFileFunctionRefusesADanglingPoleWithItsEntity) {
  const auto bad = edited("pole.step", "(#40,#41,#42)", "(#888888,#41,#42)");
  const std::string words = "entity #39: B_SPLINE_SURFACE_WITH_KNOTS parameter 4 names #888888";
  const auto key = test::seeded_key(1);
  const std::vector<std::uint8_t> payload = {'x'};
  const auto inspected = inspect_file(bad);
  ASSERT_FALSE(inspected);
  expect_parse_error(inspected.error(), words);
  const auto cover = read_cover(bad);
  ASSERT_FALSE(cover);
  expect_parse_error(cover.error(), words);
  const auto embedded = embed_file(bad, path("out.step"), payload, key);
  ASSERT_FALSE(embedded);
  expect_parse_error(embedded.error(), words);
  EXPECT_FALSE(std::filesystem::exists(path("out.step")));
  for (SuspectUse use : {SuspectUse::extract, SuspectUse::verify}) {
    const auto suspect = Suspect::read(bad, use);
    ASSERT_FALSE(suspect);
    expect_parse_error(suspect.error(), words);
  }
  const auto read = step::read_step(bad);
  ASSERT_FALSE(read);
  expect_parse_error(read.error(), words);
}

// A face OCCT would drop without a word: refused in a cover, read in a suspect (its slots are lost
// like those of any other damage).
TEST_F(HostileInput, InvalidBsplineDataIsRefusedInACoverAndReadInASuspect) {
  const auto bad = edited("knots.step", "0.271138325201,0.279620997461", "0.279620997461,0.271138325201");
  const auto embedded = embed_file(bad, path("out.step"), std::vector<std::uint8_t>{'x'}, test::seeded_key(2));
  ASSERT_FALSE(embedded);
  expect_parse_error(embedded.error(), "B-spline entity #39: u: knots not strictly increasing");
  const auto inspected = inspect_file(bad);
  ASSERT_FALSE(inspected);
  expect_parse_error(inspected.error(), "#39");
  const auto suspect = Suspect::read(bad);
  EXPECT_TRUE(suspect) << suspect.error().message;
}

TEST_F(HostileInput, TheSampleItselfPasses) {
  const auto inspected = inspect_file(sample());
  ASSERT_TRUE(inspected) << inspected.error().message;
  EXPECT_GT(inspected->surface_slots, 0u);
}

}  // namespace
}  // namespace knotmark
