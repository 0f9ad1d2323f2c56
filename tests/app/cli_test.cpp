// End to end through the knotmark program: keygen, inspect, embed, extract (original and
// registry), verify, and every bad input with its exit code and no output. Every marked file is
// also checked for exactness here, independently of the program's own checks.
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <sys/stat.h>

#include <BRepPrimAPI_MakeBox.hxx>
#include <STEPControl_Writer.hxx>

#include <fstream>

#include "knotmark/brep.h"
#include "run.h"
#include "shape_edits.h"
#include "step/occt_reader.h"

namespace knotmark::testing {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

json parse(const Ran& r) { return json::parse(r.out); }

class Cli : public ::testing::Test {
 protected:
  void SetUp() override {
    key_ = (dir_ / "owner.key").string();
    ASSERT_EQ(knotmark({"keygen", "-o", key_}).code, 0);
  }
  TempDir dir_;
  std::string key_;
};

TEST_F(Cli, HelpAndVersionListTheCommandsAndExitCodes) {
  const Ran help = knotmark({"--help"});
  EXPECT_EQ(help.code, 0);
  for (const char* cmd : {"keygen", "inspect", "embed", "extract", "verify", "batch", "Exit codes"})
    EXPECT_NE(help.out.find(cmd), std::string::npos) << cmd;
  EXPECT_EQ(knotmark({"--version"}).code, 0);
  EXPECT_EQ(knotmark({}).code, 1);
  EXPECT_EQ(knotmark({"frobnicate"}).code, 1);
}

TEST_F(Cli, KeygenWritesAPrivateFileAndRefusesToOverwrite) {
  struct stat st {};
  ASSERT_EQ(::stat(key_.c_str(), &st), 0);
  EXPECT_EQ(st.st_mode & 0777, 0600u);
  EXPECT_EQ(knotmark({"keygen", "-o", key_}).code, 2);
  const Ran forced = knotmark({"keygen", "-o", key_, "--force", "--json"});
  EXPECT_EQ(forced.code, 0);
  EXPECT_EQ(parse(forced)["key_id"].get<std::string>().size(), 16u);
}

TEST_F(Cli, InspectReportsSlotsAndCapacity) {
  const Ran r = knotmark({"inspect", sample_model().string(), "--json"});
  ASSERT_EQ(r.code, 0) << r.err;
  const json j = parse(r);
  EXPECT_EQ(j["faces_by_surface"]["bspline"].get<int>(), 12);
  EXPECT_GT(j["slots"]["surface_directions"].get<int>(), 0);
  EXPECT_GT(j["slots"]["curves"].get<int>(), 0);
  EXPECT_GT(j["capacity"]["max_payload_bytes"].get<int>(), 8);
  EXPECT_EQ(knotmark({"inspect", sample_model().string()}).code, 0);
}

TEST_F(Cli, EmbedExtractVerifyWithOriginalAndRegistry) {
  const fs::path in = sample_model(), out = dir_ / "marked.step", db = dir_ / "registry.db";
  const std::string before = read_text(in);
  const Ran embed = knotmark({"embed", in.string(), "-o", out.string(), "--key", key_, "--message", "ACME #42",
                              "--recipient", "Supplier A", "--registry", db.string(), "--verify-reread", "--json"});
  ASSERT_EQ(embed.code, 0) << embed.err;
  const json e = parse(embed);
  EXPECT_GT(e["slots"].get<int>(), 0);
  EXPECT_LE(e["max_deviation_rel"].get<double>(), 1e-12);
  EXPECT_TRUE(e["valid"].get<bool>());
  EXPECT_TRUE(e["reread_verified"].get<bool>());
  EXPECT_EQ(read_text(in), before) << "the input was modified";
  EXPECT_NE(read_text(out), before);
  expect_same_shape(in, out);

  const Ran by_original = knotmark({"extract", out.string(), "--original", in.string(), "--key", key_});
  EXPECT_EQ(by_original.code, 0) << by_original.err;
  EXPECT_EQ(by_original.out, "ACME #42\n");

  const Ran by_registry = knotmark({"extract", out.string(), "--registry", db.string(), "--key", key_, "--json"});
  ASSERT_EQ(by_registry.code, 0) << by_registry.err;
  const json x = parse(by_registry);
  EXPECT_EQ(x["message"], "ACME #42");
  EXPECT_EQ(x["recipient"], "Supplier A");
  EXPECT_EQ(x["erasures"].get<int>(), 0);

  const Ran verify = knotmark({"verify", out.string(), "--registry", db.string(), "--key", key_, "--json"});
  EXPECT_EQ(verify.code, 0) << verify.out << verify.err;
  EXPECT_EQ(parse(verify)["verdict"], "marked_identical");
  EXPECT_EQ(parse(verify)["primitives"]["modified"].get<int>(), 0);

  // Another key finds no mark; the unmarked original carries none either.
  const std::string other = (dir_ / "other.key").string();
  ASSERT_EQ(knotmark({"keygen", "-o", other}).code, 0);
  EXPECT_EQ(knotmark({"extract", out.string(), "--original", in.string(), "--key", other}).code, 4);
  EXPECT_EQ(knotmark({"verify", out.string(), "--original", in.string(), "--key", other}).code, 4);
  const Ran unmarked = knotmark({"extract", in.string(), "--original", in.string(), "--key", key_});
  EXPECT_EQ(unmarked.code, 4);
  EXPECT_TRUE(unmarked.out.empty());
}

TEST_F(Cli, ReexportModeWritesTheWholeModelThroughXde) {
  const fs::path in = sample_model(), out = dir_ / "reexported.step";
  const Ran embed = knotmark({"embed", in.string(), "-o", out.string(), "--key", key_, "--message", "via XDE",
                              "--mode", "reexport", "--json"});
  ASSERT_EQ(embed.code, 0) << embed.err;
  EXPECT_TRUE(parse(embed)["reread_verified"].get<bool>());
  EXPECT_NE(read_text(out).find("Open CASCADE"), std::string::npos);
  expect_same_shape(in, out);
  const Ran r = knotmark({"extract", out.string(), "--original", in.string(), "--key", key_});
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.out, "via XDE\n");
}

TEST_F(Cli, HexMessagesAndBinaryPayloadsPrintAsHex) {
  const fs::path in = sample_model(), out = dir_ / "marked.step";
  ASSERT_EQ(knotmark({"embed", in.string(), "-o", out.string(), "--key", key_, "--message-hex", "00ff10"}).code, 0);
  const Ran r = knotmark({"extract", out.string(), "--original", in.string(), "--key", key_});
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.out, "00ff10\n");
  EXPECT_EQ(knotmark({"embed", in.string(), "-o", out.string(), "--key", key_, "--message-hex", "0g"}).code, 1);
}

TEST_F(Cli, TooLongAMessageIsACapacityError) {
  const fs::path out = dir_ / "marked.step";
  const Ran r = knotmark({"embed", sample_model().string(), "-o", out.string(), "--key", key_, "--message",
                          std::string(200, 'x')});
  EXPECT_EQ(r.code, 3) << r.err;
  EXPECT_FALSE(fs::exists(out));
}

TEST_F(Cli, OutputOntoTheInputIsRefusedUnlessInPlace) {
  const fs::path copy = dir_ / "copy.step";
  fs::copy_file(sample_model(), copy);
  const std::string before = read_text(copy);
  EXPECT_EQ(knotmark({"embed", copy.string(), "-o", copy.string(), "--key", key_, "--message", "x"}).code, 1);
  EXPECT_EQ(read_text(copy), before);
  EXPECT_EQ(knotmark({"embed", copy.string(), "-o", copy.string(), "--key", key_, "--message", "x", "--in-place"}).code, 0);
  EXPECT_NE(read_text(copy), before);
}

TEST_F(Cli, BadInputGivesItsExitCodeAndNoOutput) {
  const std::string text = read_text(sample_model());
  std::vector<std::pair<std::string, std::string>> cases = {
      {"empty", ""},
      {"garbage", std::string("\x7f" "ELF\x02\x01\x01\0\0\0garbage\xff\xfe", 20)},
      {"truncated10", text.substr(0, text.size() / 10)},
      {"truncated50", text.substr(0, text.size() / 2)},
      {"truncated99", text.substr(0, text.size() * 99 / 100)},
      {"syntax", text.substr(0, text.find("B_SPLINE_SURFACE")) + "B_SPLINE_SURFACE(((;" +
                     text.substr(text.find("B_SPLINE_SURFACE") + 16)},
  };
  for (const auto& [name, bytes] : cases) {
    const fs::path in = dir_ / (name + ".step"), out = dir_ / (name + "-out.step");
    std::ofstream(in, std::ios::binary) << bytes;
    const Ran r = knotmark({"embed", in.string(), "-o", out.string(), "--key", key_, "--message", "x"});
    EXPECT_EQ(r.code, 2) << name << ": " << r.err;
    EXPECT_FALSE(r.err.empty()) << name;
    EXPECT_FALSE(fs::exists(out)) << name;
    EXPECT_EQ(knotmark({"inspect", in.string()}).code, 2) << name;
  }
  const fs::path out = dir_ / "out.step";
  EXPECT_EQ(knotmark({"embed", (dir_ / "missing.step").string(), "-o", out.string(), "--key", key_, "--message", "x"}).code, 2);
  EXPECT_EQ(knotmark({"embed", dir_.path().string(), "-o", out.string(), "--key", key_, "--message", "x"}).code, 2);
  EXPECT_EQ(knotmark({"embed", sample_model().string(), "-o", out.string(), "--key", (dir_ / "nokey").string(),
                      "--message", "x"}).code, 2);
  EXPECT_FALSE(fs::exists(out));
  // A box has a shape but no B-spline primitive: no capacity.
  const fs::path box = dir_ / "box.step";
  {
    STEPControl_Writer writer;
    ASSERT_EQ(writer.Transfer(BRepPrimAPI_MakeBox(10, 20, 30).Shape(), STEPControl_AsIs), IFSelect_RetDone);
    ASSERT_EQ(writer.Write(box.c_str()), IFSelect_RetDone);
  }
  const Ran r = knotmark({"inspect", box.string(), "--json"});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(parse(r)["capacity"]["max_payload_bytes"].get<int>(), 0);
  EXPECT_EQ(knotmark({"embed", box.string(), "-o", out.string(), "--key", key_, "--message", "x"}).code, 3);
  EXPECT_FALSE(fs::exists(out));
  // A mistyped registry is an unreadable input for a lookup, and no empty registry appears.
  const fs::path typo = dir_ / "marks-typo.db";
  for (const char* command : {"extract", "verify"}) {
    const Ran lookup = knotmark({command, sample_model().string(), "--registry", typo.string(), "--key", key_});
    EXPECT_EQ(lookup.code, 2) << command << ": " << lookup.err;
    EXPECT_NE(lookup.err.find("no such registry"), std::string::npos) << command << ": " << lookup.err;
  }
  EXPECT_FALSE(fs::exists(typo));
}

}  // namespace
}  // namespace knotmark::testing
