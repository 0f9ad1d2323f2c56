// End to end through the knotmark program: keygen, inspect, embed, extract (original and
// registry), verify, and every bad input with its exit code and no output. Every marked file is
// also checked for exactness here, independently of the program's own checks.
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <sys/stat.h>

#include <BRepPrimAPI_MakeBox.hxx>
#include <STEPControl_Writer.hxx>
#include <SQLiteCpp/SQLiteCpp.h>

#include <chrono>
#include <cstdio>
#include <fstream>
#include <sstream>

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

TEST_F(Cli, ExtractAndVerifyReadTheSettingsFromTheRegistryRecord) {
  // Given a mark made with settings other than the defaults, recorded in a registry
  const fs::path in = sample_model(), out = dir_ / "marked.step", db = dir_ / "registry.db";
  const Ran embed = knotmark({"embed", in.string(), "-o", out.string(), "--key", key_, "--message", "hi",
                              "--bits", "6", "--offset-range", "0.002,0.02", "--registry", db.string()});
  ASSERT_EQ(embed.code, 0) << embed.err;
  expect_same_shape(in, out);

  // When extract and verify use the registry without those flags, Then they read the mark
  const Ran by_registry = knotmark({"extract", out.string(), "--registry", db.string(), "--key", key_, "--json"});
  ASSERT_EQ(by_registry.code, 0) << by_registry.err;
  const json x = parse(by_registry);
  EXPECT_EQ(x["message"], "hi");
  EXPECT_EQ(x["erasures"].get<int>(), 0);
  EXPECT_EQ(x["settings"]["bits"], 6);
  EXPECT_EQ(x["settings"]["offset_range"], json::array({0.002, 0.02}));
  EXPECT_EQ(x["settings"]["from"], "registry");
  EXPECT_FALSE(x["settings"].contains("ignored"));
  const Ran verify = knotmark({"verify", out.string(), "--registry", db.string(), "--key", key_, "--json"});
  EXPECT_EQ(verify.code, 0) << verify.out << verify.err;
  EXPECT_EQ(parse(verify)["verdict"], "marked_identical");
  EXPECT_EQ(parse(verify)["settings"]["bits"], 6);

  // Flags that differ from the record are ignored, and said so in --json
  const Ran other_flags = knotmark({"extract", out.string(), "--registry", db.string(), "--key", key_, "--bits", "8",
                                    "--json"});
  ASSERT_EQ(other_flags.code, 0) << other_flags.err;
  EXPECT_EQ(parse(other_flags)["message"], "hi");
  EXPECT_EQ(parse(other_flags)["settings"]["bits"], 6);
  EXPECT_EQ(parse(other_flags)["settings"]["ignored"]["bits"], 8);

  // An original file carries no settings: with --original they are the flags, as given to the embed
  const Ran by_original = knotmark({"extract", out.string(), "--original", in.string(), "--key", key_, "--bits", "6",
                                    "--offset-range", "0.002,0.02"});
  EXPECT_EQ(by_original.code, 0) << by_original.err;
  EXPECT_EQ(by_original.out, "hi\n");
  const Ran without = knotmark({"extract", out.string(), "--original", in.string(), "--key", key_});
  EXPECT_EQ(without.code, 4);
  EXPECT_NE(without.err.find("--bits"), std::string::npos) << without.err;
}

TEST_F(Cli, ARecordFromBeforeTheSettingsWereStoredReadsWithTheFlagsGivenAgain) {
  // Given a mark made with --bits 6 in a registry whose record is rewritten as format 3 (no settings)
  const fs::path in = sample_model(), out = dir_ / "marked.step", db = dir_ / "registry.db";
  ASSERT_EQ(knotmark({"embed", in.string(), "-o", out.string(), "--key", key_, "--message", "hi", "--bits", "6",
                      "--registry", db.string()}).code, 0);
  expect_same_shape(in, out);
  {
    SQLite::Database sql(db.string(), SQLite::OPEN_READWRITE);
    SQLite::Statement select(sql, "SELECT record FROM covers");
    ASSERT_TRUE(select.executeStep());
    const auto* blob = static_cast<const std::uint8_t*>(select.getColumn(0).getBlob());
    json record = json::from_cbor(std::vector<std::uint8_t>(blob, blob + select.getColumn(0).getBytes()));
    record["format"] = 3;
    record.erase("settings");
    const std::vector<std::uint8_t> bytes = json::to_cbor(record);
    SQLite::Statement update(sql, "UPDATE covers SET record = ?");
    update.bind(1, bytes.data(), int(bytes.size()));
    update.exec();
  }
  // When extract reads it without flags, Then the default settings find no mark
  EXPECT_EQ(knotmark({"extract", out.string(), "--registry", db.string(), "--key", key_}).code, 4);
  // When the embed's flags are given again, Then the mark reads, and --json says from the flags
  const Ran with_flags = knotmark({"extract", out.string(), "--registry", db.string(), "--key", key_, "--bits", "6",
                                   "--json"});
  ASSERT_EQ(with_flags.code, 0) << with_flags.err;
  EXPECT_EQ(parse(with_flags)["message"], "hi");
  EXPECT_EQ(parse(with_flags)["settings"]["from"], "flags");
  EXPECT_EQ(parse(with_flags)["settings"]["bits"], 6);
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

/// `text` with the first `from` replaced by `to`.
std::string edited(std::string text, const std::string& from, const std::string& to) {
  const auto at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  return at == std::string::npos ? text : text.replace(at, from.size(), to);
}

/// `text` with every real inside CARTESIAN_POINT coordinate lists multiplied by `factor`.
std::string scaled_points(const std::string& text, double factor) {
  std::string out;
  std::size_t at = 0;
  for (std::size_t p = text.find("CARTESIAN_POINT("); p != std::string::npos; p = text.find("CARTESIAN_POINT(", p + 1)) {
    const std::size_t open = text.find('(', text.find(',', p)), close = text.find(')', open);
    out += text.substr(at, open + 1 - at);
    std::stringstream coords(text.substr(open + 1, close - open - 1));
    std::string x;
    for (bool first = true; std::getline(coords, x, ','); first = false) {
      char buf[40];
      std::snprintf(buf, sizeof buf, "%.17E", std::stod(x) * factor);
      out += (first ? "" : ",") + std::string(buf);
    }
    at = close;
  }
  return out + text.substr(at);
}

// Text that crashed OCCT's reader (SIGSEGV), overflowed the stack, ran for tens of seconds or was
// marked with a face silently dropped: every command refuses it with exit 2 and the entity's #id.
TEST_F(Cli, HostileTextIsRefusedByEveryCommandWithItsEntity) {
  const std::string text = read_text(sample_model());
  const std::string pole = "(#40,#41,#42)";
  ASSERT_NE(text.find(pole), std::string::npos) << "the sample's first B-spline surface changed";
  const std::string vertex = "#22 = VERTEX_POINT('',#23)";
  const std::string deep = std::string(100000, '(') + "0." + std::string(100000, ')');
  struct Case { std::string name, bytes, words; bool suspect_too; };
  const std::vector<Case> cases = {
      {"pole-dangling", edited(text, pole, "(#888888,#41,#42)"), "#888888, which is not in the file", true},
      {"pole-omitted", edited(text, pole, "($,#41,#42)"), "is $", true},
      {"pole-derived", edited(text, pole, "(*,#41,#42)"), "is *", true},
      {"pole-wrong-type", edited(text, pole, "(#13,#41,#42)"), "not a CARTESIAN_POINT", true},
      {"vertex-dangling", edited(text, vertex, "#22 = VERTEX_POINT('',#888888)"), "not in the file", true},
      {"self-reference", edited(text, "#20 = ORIENTED_EDGE('',*,*,#21,", "#20 = ORIENTED_EDGE('',*,*,#20,"), "cycle", true},
      {"deep-nesting", edited(text, "CARTESIAN_POINT('',(", "CARTESIAN_POINT('',(" + deep + ","), "nested too deeply", true},
      {"pole-1e308", edited(text, "#40 = CARTESIAN_POINT('',(", "#40 = CARTESIAN_POINT('',(1.E308,"), "#40", true},
      {"scaled-1e300", scaled_points(text, 1e300), "beyond the largest magnitude", true},
      {"knots-decreasing", edited(text, "0.271138325201,0.279620997461", "0.279620997461,0.271138325201"),
       "not strictly increasing", false},
  };
  const fs::path original = sample_model();
  for (const Case& c : cases) {
    SCOPED_TRACE(c.name);
    const fs::path in = dir_ / (c.name + ".step"), out = dir_ / (c.name + "-out.step");
    std::ofstream(in, std::ios::binary) << c.bytes;
    const auto t0 = std::chrono::steady_clock::now();
    const Ran embed = knotmark({"embed", in.string(), "-o", out.string(), "--key", key_, "--message", "x", "--json"});
    EXPECT_EQ(embed.code, 2) << embed.err;
    EXPECT_NE(embed.err.find(c.words), std::string::npos) << embed.err;
    EXPECT_NE(embed.err.find("entity #"), std::string::npos) << embed.err;
    EXPECT_EQ(parse(embed)["error"], to_string(Errc::parse_error)) << embed.out;
    EXPECT_FALSE(fs::exists(out));
    EXPECT_EQ(knotmark({"inspect", in.string()}).code, 2);
    if (c.suspect_too) {
      const Ran extract = knotmark({"extract", in.string(), "--original", original.string(), "--key", key_});
      EXPECT_EQ(extract.code, 2) << extract.err;
      EXPECT_NE(extract.err.find(c.words), std::string::npos) << extract.err;
      EXPECT_EQ(knotmark({"verify", in.string(), "--original", original.string(), "--key", key_}).code, 2);
    }
    // Refused before OCCT works on it: no command above took long.
    EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), 30.0);
  }
}

TEST_F(Cli, AFifoIsRefusedWithoutBlocking) {
  const fs::path fifo = dir_ / "model.step";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  for (const std::vector<std::string>& args :
       {std::vector<std::string>{"inspect", fifo.string()},
        {"embed", fifo.string(), "-o", (dir_ / "out.step").string(), "--key", key_, "--message", "x"},
        {"extract", fifo.string(), "--original", sample_model().string(), "--key", key_},
        {"extract", sample_model().string(), "--original", fifo.string(), "--key", key_}}) {
    const Ran r = knotmark(args);
    EXPECT_EQ(r.code, 2) << args[0] << ": " << r.err;
    EXPECT_NE(r.err.find("not a regular file"), std::string::npos) << r.err;
  }
}

}  // namespace
}  // namespace knotmark::testing
