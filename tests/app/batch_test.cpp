// knotmark batch: worker processes, one bad file failing alone, a registry row per success, and
// a run killed midway that resumes without losing or redoing anything.
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <chrono>
#include <fstream>
#include <thread>

#include "knotmark/knotmark.h"
#include "knotmark/registry.h"
#include "run.h"

namespace knotmark::testing {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

std::vector<json> json_lines(const std::string& text) {
  std::vector<json> out;
  std::size_t start = 0;
  while (start < text.size()) {
    const std::size_t end = text.find('\n', start);
    const std::string line = text.substr(start, end - start);
    if (!line.empty()) out.push_back(json::parse(line));
    if (end == std::string::npos) break;
    start = end + 1;
  }
  return out;
}

/// The marks of a key in the registry: issued (confirmed), and pending with their output hashes.
struct MarkCount {
  std::size_t issued = 0;
  std::vector<std::string> pending;
};
MarkCount marks_in(const fs::path& db, const std::string& key_id) {
  MarkCount count;
  auto registry = Registry::open(db);
  if (!registry) return count;
  for (std::int64_t id = 1; auto cover = registry->cover(id); ++id) {
    const auto marks = registry->marks(id, key_id);  // kept: a range over *temporary would dangle
    for (const MarkEntry& m : *marks) m.pending ? count.pending.push_back(m.output_hash) : void(++count.issued);
  }
  return count;
}

std::string key_id_of(const std::string& key) {
  return json::parse(knotmark({"keygen", "-o", key, "--force", "--json"}).out)["key_id"];
}

TEST(Batch, CorpusWithOneCorruptFileFailsAlone) {
  const fs::path corpus = corpus_dir();
  if (!fs::is_directory(corpus)) GTEST_SKIP() << "no corpus at " << corpus;
  TempDir dir;
  const std::string key = (dir / "k.key").string();
  const std::string id = key_id_of(key);
  const std::string message = "lot 7";
  // Twenty corpus files from a dozen exporters that mark cleanly (the exactness of every corpus
  // file is the brep and pipeline tests' business; this test is about the batch), and one
  // truncated copy of a good file.
  static const char* const names[] = {
      "m5stack__Watch_Bottom.stp", "nistswift__nist_ctc_02_asme1_rc.stp", "nistswift__nist_ctc_02_asme1_ap242-e2.stp",
      "occt__bug31670_russian.stp", "occt__bug32596_abc_0_13.step", "occt__bug33398.step", "occt__r0901_ec.stp",
      "occt__trj2_io1-ca-214.stp", "occt__trj3_s1-al-214.stp", "occt__trj3_s1-id-203.stp",
      "occt__trj6_k1-td-214.stp", "occt__trj8_as1-tu-214.stp", "occt__trj8_k1-db-214.stp",
      "pyocccore__as1-oc-214.stp", "voron2__BMGobius_Body_A.STEP", "voron2__MKS_GenL_v1.0_Bracket_A.step",
      "voron2__indicator_mount_plunger_typ.STEP", "occt__bug24595_281390.stp", "stretch__Shoulder_Mount_CAD.stp",
      "ender3__E_idler_tensioner.step"};
  std::vector<fs::path> inputs;
  for (const char* name : names) {
    ASSERT_TRUE(fs::exists(corpus / name)) << name;
    inputs.push_back(corpus / name);
  }
  const fs::path corrupt = dir / "corrupt.step";
  {
    const std::string text = read_text(inputs.front());
    std::ofstream(corrupt, std::ios::binary) << text.substr(0, text.size() / 2);
  }
  const fs::path manifest = dir / "manifest.csv";
  {
    std::ofstream m(manifest);
    m << "input,output,message,recipient\n";
    for (std::size_t i = 0; i < inputs.size(); ++i)
      m << '"' << inputs[i].string() << "\",\"" << (dir / ("out-" + std::to_string(i) + ".step")).string() << "\","
        << message << ",recipient " << i << '\n';
    m << corrupt.string() << ',' << (dir / "out-corrupt.step").string() << ',' << message << ",nobody\n";
  }
  const fs::path db = dir / "r.db";
  const Ran r = knotmark({"batch", manifest.string(), "-j", "2", "--key", key, "--registry", db.string(),
                          "--accept-low-redundancy", "--json"});
  // Only the corrupt file may fail.
  std::size_t ok = 0, failed = 0;
  for (const json& line : json_lines(r.out)) {
    if (line.contains("summary")) continue;
    if (line["ok"].get<bool>()) {
      ++ok;
      continue;
    }
    const std::string input = line["input"].get<std::string>();
    if (input == corrupt.string()) {
      ++failed;
      EXPECT_EQ(line["exit_code"].get<int>(), 2) << line.dump();
    } else {
      ADD_FAILURE() << "a good file failed: " << line.dump();
    }
  }
  EXPECT_EQ(r.code, 2) << r.err;  // the worst file's exit code
  EXPECT_EQ(failed, 1u);
  EXPECT_EQ(ok, inputs.size());
  EXPECT_FALSE(fs::exists(dir / "out-corrupt.step"));
  EXPECT_EQ(marks_in(db, id).issued, ok);
  EXPECT_TRUE(marks_in(db, id).pending.empty());
  for (std::size_t i = 0; i < inputs.size(); i += 7) {  // a few outputs carry their message
    const fs::path output = dir / ("out-" + std::to_string(i) + ".step");
    const Ran x = knotmark({"extract", output.string(), "--registry", db.string(), "--key", key, "--json"});
    ASSERT_EQ(x.code, 0) << inputs[i] << ": " << x.err;
    EXPECT_EQ(json::parse(x.out)["recipient"], "recipient " + std::to_string(i));
  }
}

TEST(Batch, KilledMidwayResumesWithoutLosingOrRedoing) {
  TempDir dir;
  const fs::path in = dir / "in", out = dir / "out", db = dir / "r.db";
  fs::create_directories(in);
  for (int sides = 5; sides <= 16; ++sides)
    ASSERT_EQ(program(KNOTMARK_SAMPLE_MODEL, {(in / ("duct" + std::to_string(sides) + ".step")).string(), "--sides",
                                              std::to_string(sides)}).code, 0);
  const std::string key = (dir / "k.key").string();
  const std::string id = key_id_of(key);
  const std::vector<std::string> args = {"batch", in.string(), "--output-dir", out.string(), "--message", "resume",
                                         "-j", "2", "--key", key, "--registry", db.string(), "--accept-low-redundancy"};
  const int pid = spawn_knotmark(args);
  // Kill it once some, not all, outputs exist.
  for (int i = 0; i < 600 && (!fs::exists(out) || std::distance(fs::directory_iterator(out), {}) < 3); ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  kill_group(pid);
  std::size_t done_before = 0;
  for (const auto& e : fs::directory_iterator(out)) done_before += e.path().extension() == ".step";
  ASSERT_GE(done_before, 1u);

  std::vector<std::string> resume = args;
  resume.push_back("--json");
  const Ran r = knotmark(resume);
  ASSERT_EQ(r.code, 0) << r.err;
  std::size_t skipped = 0, marked = 0;
  for (const json& line : json_lines(r.out)) {
    if (line.contains("summary")) continue;
    EXPECT_TRUE(line["ok"].get<bool>()) << line.dump();
    (line["skipped"].get<bool>() ? skipped : marked) += 1;
  }
  EXPECT_EQ(skipped + marked, 12u);
  // Outputs whose mark reached the registry are skipped; one killed between its rename and its
  // registry row is redone (the registry had not confirmed it).
  EXPECT_GE(skipped + 2, done_before);
  EXPECT_LE(skipped, done_before);
  // Every copy is confirmed once. A worker killed between recording its mark as pending and
  // publishing the copy leaves that pending row without a copy (never a copy without a row).
  const MarkCount count = marks_in(db, id);
  EXPECT_EQ(count.issued, 12u) << "a complete file was marked twice, or one was lost";
  EXPECT_LE(count.pending.size(), 2u);  // at most one per worker killed
  for (const auto& e : fs::directory_iterator(out)) {
    if (e.path().extension() != ".step") continue;  // a killed worker's temporary is no copy
    auto hash = file_hash(e.path());
    ASSERT_TRUE(hash);
    EXPECT_EQ(std::count(count.pending.begin(), count.pending.end(), *hash), 0) << e.path() << " is only pending";
  }
  // Done means done: a third run skips everything.
  const Ran again = knotmark(resume);
  EXPECT_EQ(again.code, 0);
  for (const json& line : json_lines(again.out))
    if (!line.contains("summary")) {
      EXPECT_TRUE(line["skipped"].get<bool>()) << line.dump();
    }
}

}  // namespace
}  // namespace knotmark::testing
