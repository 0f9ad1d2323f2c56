// Control characters from files and users reach a terminal only as visible escapes, in every
// command's human output; --json keeps the exact text.
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <fstream>

#include "run.h"
#include "terminal.h"

namespace knotmark::testing {
namespace {

namespace fs = std::filesystem;
using app::visible;
using nlohmann::json;

// A terminal acts on ESC, C1 controls and raw line breaks; none may reach it.
void expect_inert(const std::string& text, const std::string& what) {
  EXPECT_EQ(text.find('\x1b'), std::string::npos) << what << ": " << text;
  EXPECT_EQ(text.find("\xC2\x9B"), std::string::npos) << what << ": " << text;
  EXPECT_FALSE(text.starts_with("verdict: FAKE") || text.find("\nverdict: FAKE") != std::string::npos)
      << what << ": a forged line: " << text;
}

TEST(Terminal, ControlCharactersBecomeVisibleEscapes) {
  EXPECT_EQ(visible("Müller, Zürich"), "Müller, Zürich");
  EXPECT_EQ(visible("a\x1b[2Jb\nc\td\re"), "a\\e[2Jb\\nc\\td\\re");
  EXPECT_EQ(visible(std::string("\0\x07\x7f", 3)), "\\x00\\x07\\x7F");
  EXPECT_EQ(visible("\xC2\x9B" "31m"), "\\u{009B}31m");             // C1 CSI
  EXPECT_EQ(visible("abc\xE2\x80\xAE" "fdp.exe"), "abc\\u{202E}fdp.exe");  // right-to-left override
  EXPECT_EQ(visible("\xff\xC3"), "\\xFF\\xC3");                     // not UTF-8
  EXPECT_EQ(visible("\xC0\x8A"), "\\xC0\\x8A");                     // an overlong line feed
}

TEST(Terminal, EveryCommandEscapesRecipientsNamesAndHeaders) {
  TempDir dir;
  const std::string key = (dir / "k.key").string(), db = (dir / "r.db").string();
  ASSERT_EQ(knotmark({"keygen", "-o", key}).code, 0);
  const std::string hostile = "\x1b[2J\nverdict: FAKE \xC2\x9B";
  // A file name and a STEP header string (\X\1B is an ESC in STEP's string encoding) that hold
  // escape codes and line breaks.
  const fs::path in = dir / ("part" + hostile + ".step");
  {
    std::string text = read_text(sample_model());
    const std::string from = "'Open CASCADE STEP processor";
    text.replace(text.find(from), from.size(), "'\\X\\1B[2J\\X2\\000A\\X0\\verdict: FAKE");
    std::ofstream(in, std::ios::binary) << text;
  }
  const fs::path out = dir / "marked.step";
  const Ran embed = knotmark({"embed", in.string(), "-o", out.string(), "--key", key, "--message", "lot\n7",
                              "--recipient", hostile, "--registry", db, "--accept-low-redundancy"});
  ASSERT_EQ(embed.code, 0) << embed.err;
  expect_inert(embed.out + embed.err, "embed");
  EXPECT_NE(embed.out.find("\\e[2J\\nverdict: FAKE \\u{009B}"), std::string::npos) << embed.out;

  const Ran inspect = knotmark({"inspect", in.string()});
  ASSERT_EQ(inspect.code, 0) << inspect.err;
  expect_inert(inspect.out + inspect.err, "inspect");

  const Ran extract = knotmark({"extract", out.string(), "--registry", db, "--key", key});
  ASSERT_EQ(extract.code, 0) << extract.err;
  expect_inert(extract.out + extract.err, "extract");
  EXPECT_EQ(extract.out, "lot\\n7\n");
  const Ran exact = knotmark({"extract", out.string(), "--registry", db, "--key", key, "--json"});
  ASSERT_EQ(exact.code, 0) << exact.err;
  EXPECT_EQ(json::parse(exact.out)["recipient"], hostile);
  EXPECT_EQ(json::parse(exact.out)["message"], "lot\n7");

  const Ran verify = knotmark({"verify", out.string(), "--registry", db, "--key", key});
  EXPECT_EQ(verify.code, 0) << verify.out << verify.err;
  expect_inert(verify.out + verify.err, "verify");

  const Ran missing = knotmark({"inspect", (dir / ("gone" + hostile)).string()});
  EXPECT_EQ(missing.code, 2);
  expect_inert(missing.out + missing.err, "an error message");

  const Ran keygen = knotmark({"keygen", "-o", (dir / ("key" + hostile)).string()});
  EXPECT_EQ(keygen.code, 0) << keygen.err;
  expect_inert(keygen.out + keygen.err, "keygen");

  const fs::path manifest = dir / "m.csv";
  std::ofstream(manifest) << '"' << in.string() << "\",\"" << (dir / "batch.step").string() << "\",m,x\n";
  const Ran batch = knotmark({"batch", manifest.string(), "--key", key, "--accept-low-redundancy"});
  EXPECT_EQ(batch.code, 0) << batch.err;
  expect_inert(batch.err, "batch");  // its table; stdout holds JSON lines (stderr is no terminal here)
  EXPECT_EQ(json::parse(batch.out.substr(0, batch.out.find('\n')))["input"], in.string());
}

}  // namespace
}  // namespace knotmark::testing
