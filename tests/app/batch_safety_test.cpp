// knotmark batch under hostile manifests and faults: outputs that would replace the key, the
// registry, the manifest or an input are refused before any work; a resumed row is skipped only
// when its output provably carries that row's mark; workers die with their parent.
#include <gtest/gtest.h>
#include <SQLiteCpp/SQLiteCpp.h>
#include <nlohmann/json.hpp>
#include <signal.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <fstream>
#include <thread>

#include "run.h"
#include "shape_edits.h"

namespace knotmark::testing {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

struct Rows {
  std::vector<json> rows;
  json summary;
};

Rows results(const Ran& r) {
  Rows out;
  std::istringstream lines(r.out);
  for (std::string line; std::getline(lines, line);) {
    if (line.empty()) continue;
    json j = json::parse(line);
    (j.contains("summary") ? out.summary : out.rows.emplace_back()) = std::move(j);
  }
  // Rows are printed as they finish; in row order here.
  std::sort(out.rows.begin(), out.rows.end(), [](const json& a, const json& b) { return a["row"] < b["row"]; });
  return out;
}

class BatchSafety : public ::testing::Test {
 protected:
  void SetUp() override {
    key_ = (dir_ / "k.key").string();
    ASSERT_EQ(knotmark({"keygen", "-o", key_}).code, 0);
    fs::copy_file(sample_model(), in_);
  }
  void write_manifest(const std::string& text) { std::ofstream(manifest_, std::ios::binary) << text; }
  Ran batch(std::vector<std::string> extra = {}) {
    std::vector<std::string> args = {"batch", manifest_.string(), "--key", key_, "--registry", db_.string(),
                                     "--accept-low-redundancy", "--json"};
    args.insert(args.end(), extra.begin(), extra.end());
    return knotmark(args);
  }
  json extracted(const fs::path& file) {
    const Ran x = knotmark({"extract", file.string(), "--registry", db_.string(), "--key", key_, "--json"});
    EXPECT_EQ(x.code, 0) << x.err;
    return x.code == 0 ? json::parse(x.out) : json{};
  }
  TempDir dir_;
  std::string key_;
  fs::path in_ = dir_ / "part.step", manifest_ = dir_ / "m.csv", db_ = dir_ / "r.db";
};

TEST_F(BatchSafety, OutputsThatWouldReplaceProtectedFilesAreRefusedBeforeAnyWork) {
  ASSERT_EQ(knotmark({"embed", in_.string(), "-o", (dir_ / "first.step").string(), "--key", key_, "--message", "m",
                      "--registry", db_.string(), "--accept-low-redundancy"}).code, 0);
  fs::copy_file(sample_model(), dir_ / "other.step");
  write_manifest("input,output,message,recipient\n"
                 "part.step,fine.step,m,a\n"
                 "part.step,k.key,m,b\n"
                 "part.step,r.db,m,c\n"
                 "part.step,r.db-wal,m,c\n"
                 "part.step,m.csv,m,d\n"
                 "part.step,other.step,m,e\n"
                 "other.step,part.step,m,f\n"
                 "part.step,fine.step,m,g\n"
                 "part.step,sub/../k.key,m,h\n");
  fs::create_hard_link(key_, dir_ / "key-link.step");
  std::ofstream(manifest_, std::ios::app) << "part.step,key-link.step,m,i\n";
  const std::string key = read_text(key_), db = read_text(db_), manifest = read_text(manifest_);
  const Ran r = batch();
  EXPECT_EQ(r.code, 1) << r.err;
  // Each refused row on a line of its own, naming the output and what it would replace.
  auto line_of = [&](int row) {
    const std::string start = "m.csv: row " + std::to_string(row) + ": output ";
    const auto at = r.err.find(start);
    return at == std::string::npos ? std::string() : r.err.substr(at, r.err.find('\n', at) - at);
  };
  const std::vector<std::pair<int, std::string>> refused = {
      {3, "k.key is the key file"}, {4, "r.db is the registry"}, {5, "r.db-wal is the registry's journal"},
      {6, "m.csv is the manifest"}, {7, "other.step is the input of row 8"}, {8, "part.step is the input of row 2"},
      {9, "fine.step is the output of row 2"}, {10, "sub/../k.key is the key file"}, {11, "key-link.step is the key file"}};
  for (const auto& [row, why] : refused) {
    const std::string line = line_of(row);
    EXPECT_TRUE(line.size() >= why.size() && line.compare(line.size() - why.size(), why.size(), why) == 0)
        << "row " << row << ": want '" << why << "', got '" << line << "'\n" << r.err;
  }
  EXPECT_EQ(r.err.find("row 2:"), std::string::npos) << r.err;
  EXPECT_EQ(json::parse(r.out)["refused"].size(), 9u) << r.out;
  EXPECT_FALSE(fs::exists(dir_ / "fine.step")) << "work started before the refusal";
  EXPECT_EQ(read_text(key_), key);
  EXPECT_EQ(read_text(db_), db);
  EXPECT_EQ(read_text(manifest_), manifest);
  EXPECT_EQ(read_text(dir_ / "other.step"), read_text(sample_model()));
}

TEST_F(BatchSafety, OutputsOutsideTheOutputFolderAreRefused) {
  const fs::path out = dir_ / "out";
  fs::create_directories(out);
  fs::create_symlink(dir_.path(), out / "up");
  write_manifest("part.step,a.step,m\npart.step,../escaped.step,m\npart.step," + (dir_ / "abs.step").string() +
                 ",m\npart.step,up/link.step,m\n");
  const Ran r = batch({"--output-dir", out.string()});
  EXPECT_EQ(r.code, 1) << r.err;
  for (const char* row : {"row 2: output ", "row 3: output ", "row 4: output "})
    EXPECT_NE(r.err.find(std::string(row)), std::string::npos) << row << "\n" << r.err;
  EXPECT_NE(r.err.find("is outside the output folder"), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find("row 1:"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(out / "a.step"));

  // Inside it, relative outputs land in the output folder.
  write_manifest("part.step,a.step,m\n");
  const Ran ok = batch({"--output-dir", out.string()});
  ASSERT_EQ(ok.code, 0) << ok.err;
  expect_same_shape(in_, out / "a.step");
}

TEST_F(BatchSafety, ResumeSkipsOnlyARowWhoseOutputCarriesItsMessageAndRecipient) {
  const fs::path a = dir_ / "a.step", b = dir_ / "b.step";
  auto run = [&](const std::string& rows) {
    write_manifest("input,output,message,recipient\n" + rows);
    const Ran r = batch();
    EXPECT_EQ(r.code, 0) << r.err;
    std::vector<bool> skipped;
    for (const json& row : results(r).rows) skipped.push_back(row["skipped"].get<bool>());
    return skipped;
  };
  EXPECT_EQ(run("part.step,a.step,lot 1,alice\npart.step,b.step,lot 2,bob\n"), (std::vector<bool>{false, false}));
  expect_same_shape(in_, a);
  EXPECT_EQ(run("part.step,a.step,lot 1,alice\npart.step,b.step,lot 2,bob\n"), (std::vector<bool>{true, true}));
  // The recipient changed: the registry holds no mark of this file for carol.
  EXPECT_EQ(run("part.step,a.step,lot 1,carol\npart.step,b.step,lot 2,bob\n"), (std::vector<bool>{false, true}));
  EXPECT_EQ(extracted(a)["recipient"], "carol");
  // The message changed.
  EXPECT_EQ(run("part.step,a.step,lot 3,carol\npart.step,b.step,lot 2,bob\n"), (std::vector<bool>{false, true}));
  EXPECT_EQ(extracted(a)["message"], "lot 3");
  // The output holds another row's copy (registered, but for bob's message).
  fs::copy_file(b, a, fs::copy_options::overwrite_existing);
  EXPECT_EQ(run("part.step,a.step,lot 3,carol\npart.step,b.step,lot 2,bob\n"), (std::vector<bool>{false, true}));
  EXPECT_EQ(extracted(a)["message"], "lot 3");
  expect_same_shape(in_, a);
}

TEST_F(BatchSafety, AResumeConfirmsAPendingMarkWhoseCopyItProves) {
  write_manifest("part.step,a.step,lot 1,alice\n");
  ASSERT_EQ(batch().code, 0);
  // As a run killed between publishing the copy and confirming its mark leaves it.
  SQLite::Database(db_.string(), SQLite::OPEN_READWRITE).exec("UPDATE marks SET state = 'pending'");
  const Ran r = batch();
  ASSERT_EQ(r.code, 0) << r.err;
  ASSERT_EQ(results(r).rows.size(), 1u);
  EXPECT_TRUE(results(r).rows[0]["skipped"].get<bool>());
  SQLite::Database registry(db_.string(), SQLite::OPEN_READONLY);
  EXPECT_EQ(registry.execAndGet("SELECT group_concat(state) FROM marks").getString(), "issued");
  expect_same_shape(in_, dir_ / "a.step");
}

TEST_F(BatchSafety, ByteOrderMarkAndQuotedLineBreaksReadAsOneRowEach) {
  write_manifest("\xEF\xBB\xBFinput,output,message,recipient\r\n"
                 "part.step,a.step,\"lot 7\nline two, with \"\"quotes\"\"\",\"ACME\nEurope\"\r\n");
  const Ran r = batch();
  ASSERT_EQ(r.code, 0) << r.err;
  const Rows rows = results(r);
  ASSERT_EQ(rows.rows.size(), 1u) << r.out;
  EXPECT_EQ(rows.rows[0]["row"], 2);
  const json x = extracted(dir_ / "a.step");
  EXPECT_EQ(x["message"], "lot 7\nline two, with \"quotes\"");
  EXPECT_EQ(x["recipient"], "ACME\nEurope");
  expect_same_shape(in_, dir_ / "a.step");
}

TEST_F(BatchSafety, WorkersShareANewRegistry) {
  std::string rows;
  for (int i = 0; i < 4; ++i) rows += "part.step,out" + std::to_string(i) + ".step,lot " + std::to_string(i) + ",r\n";
  write_manifest(rows);
  const Ran r = batch({"-j", "4"});
  EXPECT_EQ(r.code, 0) << r.err;
  for (const json& row : results(r).rows) EXPECT_TRUE(row["ok"].get<bool>()) << row.dump();
  for (int i = 0; i < 4; ++i) EXPECT_EQ(extracted(dir_ / ("out" + std::to_string(i) + ".step"))["message"], "lot " + std::to_string(i));
  expect_same_shape(in_, dir_ / "out3.step");
}

std::vector<pid_t> children_of(pid_t parent) {
  std::vector<pid_t> out;
  for (const auto& entry : fs::directory_iterator("/proc")) {
    const std::string name = entry.path().filename().string();
    if (name.find_first_not_of("0123456789") != std::string::npos) continue;
    std::ifstream stat(entry.path() / "stat");
    std::string line;
    std::getline(stat, line);
    const auto close = line.rfind(')');
    if (close == std::string::npos) continue;
    std::istringstream fields(line.substr(close + 2));
    char state = 0;
    pid_t ppid = 0;
    if (fields >> state >> ppid && ppid == parent) out.push_back(pid_t(std::stoi(name)));
  }
  return out;
}

// Alive: present in /proc and not a zombie waiting to be reaped.
bool alive(pid_t pid) {
  std::ifstream stat("/proc/" + std::to_string(pid) + "/stat");
  std::string line;
  if (!std::getline(stat, line)) return false;
  const auto close = line.rfind(')');
  return close != std::string::npos && close + 2 < line.size() && line[close + 2] != 'Z' && line[close + 2] != 'X';
}

TEST_F(BatchSafety, WorkersDieWithTheirParent) {
  const fs::path in = dir_ / "in", out = dir_ / "out";
  fs::create_directories(in);
  // Large enough that a worker is still marking long after its parent was killed.
  for (int i = 0; i < 2; ++i)
    ASSERT_EQ(program(KNOTMARK_SAMPLE_MODEL, {(in / ("big" + std::to_string(i) + ".step")).string(), "--sides", "40",
                                              "--sections", "16"}).code, 0);
  const int pid = spawn_knotmark({"batch", in.string(), "--output-dir", out.string(), "--message", "m", "-j", "2",
                                  "--key", key_, "--accept-low-redundancy"});
  std::vector<pid_t> workers;
  for (int i = 0; i < 400 && workers.size() < 2; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(25));
    workers = children_of(pid);
  }
  ASSERT_FALSE(workers.empty()) << "no worker started";
  ::kill(pid, SIGKILL);  // the parent alone, not its process group
  int status = 0;
  ::waitpid(pid, &status, 0);
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  for (pid_t w : workers) EXPECT_FALSE(alive(w)) << "worker " << w << " outlived its parent";
  ::kill(-pid, SIGKILL);  // whatever is left of the group
}

TEST_F(BatchSafety, AManifestThatIsAFifoIsRefusedWithoutBlocking) {
  // Given a FIFO nobody writes to, named as the manifest
  fs::remove(manifest_);
  ASSERT_EQ(::mkfifo(manifest_.c_str(), 0600), 0);
  // When batch is run on it, Then it refuses at once and writes nothing
  const Ran r = batch();
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_NE(r.err.find("not a regular file"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(db_));
}

}  // namespace
}  // namespace knotmark::testing
