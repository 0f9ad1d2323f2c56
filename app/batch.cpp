// knotmark batch (MANIFEST.csv | DIR): marks many files, each in its own worker process
// (OCCT 7.6's STEP translator is not thread-safe), resumably and shardably.
#include <poll.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <csignal>
#include <cstdlib>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <map>
#include <optional>
#include <sstream>
#include <thread>

#include "cli.h"
#include "knotmark/registry.h"
#include "manifest.h"
#include "options.h"
#include "output_check.h"
#include "payload.h"
#include "terminal.h"

namespace knotmark::app {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

using Job = ManifestRow;  // paths resolved

struct Outcome {
  int code = exit_internal;
  bool skipped = false;
  std::string message;  ///< error message or summary
  double seconds = 0;
};

struct BatchOptions {
  std::string source, output_dir, message, recipient, registry, shard;
  unsigned jobs = std::max(1u, std::thread::hardware_concurrency());
  MarkFlags mark;
};

// Inputs are relative to the manifest's folder, outputs to the output folder when one is given.
Result<std::vector<Job>> read_manifest(const fs::path& path, const std::string& output_dir) {
  std::error_code ec;
  if (!fs::is_regular_file(path, ec))  // a FIFO would block the read forever
    return fail(Errc::io_error, path.string() + ": the manifest is not a regular file");
  std::ifstream in(path, std::ios::binary);
  std::ostringstream text;
  if (!in || !(text << in.rdbuf())) return fail(Errc::io_error, path.string() + ": cannot read the manifest");
  auto rows = parse_manifest(text.str());
  if (!rows) return fail(rows.error().code, path.string() + ": " + rows.error().message);
  const fs::path base = path.parent_path(), output_base = output_dir.empty() ? base : fs::path(output_dir);
  for (Job& job : *rows) {
    job.input = (base / job.input).string();  // an absolute path replaces the base
    job.output = (output_base / job.output).string();
  }
  return rows;
}

Result<std::vector<Job>> jobs_for(const BatchOptions& o) {
  if (!fs::is_directory(o.source)) {
    if (!fs::exists(o.source)) return fail(Errc::io_error, o.source + ": no such manifest or folder");
    return read_manifest(o.source, o.output_dir);
  }
  if (o.output_dir.empty() || o.message.empty())
    return fail(Errc::invalid_argument, "a folder needs --output-dir and --message");
  std::vector<fs::path> files;
  for (const auto& entry : fs::directory_iterator(o.source)) {
    std::string ext = entry.path().extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return char(std::tolower(c)); });
    if (entry.is_regular_file() && (ext == ".step" || ext == ".stp")) files.push_back(entry.path());
  }
  std::sort(files.begin(), files.end());
  std::vector<Job> jobs;
  for (std::size_t i = 0; i < files.size(); ++i)
    jobs.push_back({i + 1, files[i].string(), (fs::path(o.output_dir) / files[i].filename()).string(),
                    o.message, o.recipient});
  return jobs;
}

// "I/N": this worker takes rows whose 0-based position p has p % N == I.
Result<std::pair<std::size_t, std::size_t>> parse_shard(const std::string& shard) {
  if (shard.empty()) return std::pair<std::size_t, std::size_t>{0, 1};
  std::size_t index = 0, count = 0;
  char slash = 0;
  std::istringstream in(shard);
  if (!(in >> index >> slash >> count) || slash != '/' || count == 0 || index >= count || !in.eof())
    return fail(Errc::invalid_argument, "--shard wants I/N with 0 <= I < N, got '" + shard + "'");
  return std::pair{index, count};
}

// Covers looked at when proving a row done: the registry ranks the covers that share primitives
// with the output, and an input registered in many versions may not rank first.
constexpr std::size_t resume_covers_tried = 16;

// Done means proven: the output decodes under the key, from the cover of this row's input, to
// this row's message; with a registry, the registry also holds a mark of that cover for this
// message and this recipient whose output hash is the file's. A row whose message or recipient
// changed, or whose output holds another copy, is marked again.
bool already_done(const Job& job, const BatchOptions& o, const MarkOptions& options, const SecretKey& key) {
  if (!fs::exists(job.output)) return false;
  const std::vector<std::uint8_t> payload(job.message.begin(), job.message.end());
  auto suspect = Suspect::read(job.output, SuspectUse::extract);
  if (!suspect) return false;
  auto carries_payload = [&](const Cover& cover) {
    auto extraction = extract(*suspect, cover, key);
    return extraction && extraction->decoded.payload == payload;
  };
  if (o.registry.empty()) {
    auto cover = read_cover(job.input, options);
    return cover && carries_payload(*cover);
  }
  auto registry = Registry::open_existing(o.registry);
  auto input_hash = file_hash(job.input), output_hash = file_hash(job.output);
  if (!registry || !input_hash || !output_hash) return false;
  auto matches = registry->find_covers(suspect->fingerprints(), resume_covers_tried);
  if (!matches) return false;
  for (const CoverMatch& match : *matches) {
    auto entry = registry->cover(match.cover_id);
    if (!entry || entry->source_hash != *input_hash) continue;
    auto marks = registry->marks(match.cover_id, key_id(key));
    if (!marks) continue;
    const auto mark = std::find_if(marks->begin(), marks->end(), [&](const MarkEntry& m) {
      return m.payload == payload && m.recipient == job.recipient && m.output_hash == *output_hash;
    });
    if (mark == marks->end() ||
        !carries_payload({std::move(entry->record), entry->fingerprint, entry->source_name, entry->source_hash}))
      continue;
    // A run killed between publishing and confirming left the mark pending: the copy is proven
    // now. A confirmation that fails leaves it pending, which extraction reads all the same.
    if (mark->pending) static_cast<void>(registry->confirm_mark(mark->id));
    return true;
  }
  return false;
}

// Runs in the worker process.
Outcome run_job(const Job& job, const BatchOptions& o, const MarkOptions& options, const SecretKey& key) {
  const auto start = Clock::now();
  Outcome out;
  auto finish = [&](int code, std::string message) {
    out.code = code;
    out.message = std::move(message);
    out.seconds = std::chrono::duration<double>(Clock::now() - start).count();
    return out;
  };
  if (already_done(job, o, options, key)) {
    out.skipped = true;
    return finish(exit_ok, "already marked and verified");
  }
  const std::vector<std::uint8_t> payload(job.message.begin(), job.message.end());
  if (payload.empty()) return finish(exit_usage, "empty message");
  if (auto dir = fs::path(job.output).parent_path(); !dir.empty()) {
    std::error_code ec;
    fs::create_directories(dir, ec);
  }
  std::optional<Registry> registry;
  if (!o.registry.empty()) {
    auto opened = Registry::open(o.registry);
    if (!opened) return finish(exit_code(opened.error().code), opened.error().message);
    registry.emplace(std::move(*opened));
  }
  auto summary = registry ? embed_file(job.input, job.output, payload, key, *registry, job.recipient, options)
                          : embed_file(job.input, job.output, payload, key, options);
  if (!summary) return finish(exit_code(summary.error().code), summary.error().message);
  std::ostringstream text;
  text << summary->slots << " slots, max deviation " << summary->check.max_deviation_rel;
  if (summary->slots_unmarked > 0) text << ", " << summary->slots_unmarked << " left unmarked (faces failing when marked)";
  return finish(exit_ok, text.str());
}

// The worker's outcome travels to the parent as one JSON line on a pipe.
std::string encode(const Outcome& o) {
  return nlohmann::json{{"code", o.code}, {"skipped", o.skipped}, {"message", o.message}, {"seconds", o.seconds}}.dump();
}
Outcome decode(const std::string& line, int status) {
  try {
    const auto j = nlohmann::json::parse(line);
    return {j.at("code").get<int>(), j.at("skipped").get<bool>(), j.at("message").get<std::string>(),
            j.at("seconds").get<double>()};
  } catch (const std::exception&) {
    std::string why = WIFSIGNALED(status) ? "worker killed by signal " + std::to_string(WTERMSIG(status))
                                          : "worker ended without a result";
    return {exit_internal, false, why, 0};
  }
}

struct Running {
  Job job;
  int fd = -1;
  std::string output;
};

void draw_progress(std::size_t done, std::size_t total, std::size_t failed, Clock::time_point start) {
  const double elapsed = std::chrono::duration<double>(Clock::now() - start).count();
  const double eta = done ? elapsed / double(done) * double(total - done) : 0;
  const int width = 30, filled = total ? int(width * done / total) : width;
  std::fprintf(stderr, "\r[%s%s] %zu/%zu  %zu failed  %.0fs elapsed  ETA %.0fs ", std::string(filled, '#').c_str(),
               std::string(width - filled, '.').c_str(), done, total, failed, elapsed, eta);
  std::fflush(stderr);
}

// What no output of the batch may replace: the files every embed is told of (key, manifest), and
// the registry with its journals (which the registry's embed_file protects on its own).
std::vector<ProtectedFile> kept_files(const BatchOptions& o, const MarkOptions& options) {
  std::vector<ProtectedFile> files = options.protected_files;
  if (!o.registry.empty())
    for (const char* suffix : {"", "-wal", "-shm", "-journal"})
      files.push_back({o.registry + suffix, *suffix ? "registry's journal" : "registry"});
  return files;
}

// Refused rows, each named, and the run stops before any file is written.
int report_refusals(const std::vector<Refusal>& refusals, const BatchOptions& o) {
  const std::string where = fs::is_directory(o.source) ? "" : o.source + ": ";
  nlohmann::json rows = nlohmann::json::array();
  for (const Refusal& r : refusals) {
    std::cerr << "knotmark: " << visible(where + "row " + std::to_string(r.row) + ": " + r.why) << '\n';
    rows.push_back({{"row", r.row}, {"message", r.why}});
  }
  const std::string message = std::to_string(refusals.size()) + (refusals.size() == 1 ? " row" : " rows") +
                              " would replace a file that must stay; nothing was marked";
  std::cerr << "knotmark: " << message << '\n';
  if (o.mark.json) print_json({{"ok", false}, {"error", to_string(Errc::invalid_argument)}, {"message", message}, {"refused", rows}});
  return exit_usage;
}

// A worker dies with the batch: the kernel kills it when the parent ends, and a parent that ended
// before that was set up is caught by the worker's new parent id.
void die_with_parent(pid_t parent) {
  ::prctl(PR_SET_PDEATHSIG, SIGKILL);
  if (::getppid() != parent) ::_exit(exit_internal);
}

int run_batch(const BatchOptions& o) {
  const bool json = o.mark.json || !::isatty(STDERR_FILENO);
  auto options = mark_options(o.mark);
  if (!options) return report_error(options.error(), o.mark.json);
  options->protected_files.push_back({o.mark.key_file, "key file"});
  if (fs::is_regular_file(o.source)) options->protected_files.push_back({o.source, "manifest"});
  auto key = load_key(o.mark);
  if (!key) return report_error(key.error(), o.mark.json);
  auto shard = parse_shard(o.shard);
  if (!shard) return report_error(shard.error(), o.mark.json);
  auto all = jobs_for(o);
  if (!all) return report_error(all.error(), o.mark.json);
  // Every row of the manifest is checked, not only this shard's: shards write the same folder.
  if (auto refusals = refused_outputs(*all, kept_files(o, *options), o.output_dir); !refusals.empty())
    return report_refusals(refusals, o);
  // Created here, once: workers that all create a new registry at the same moment find it locked.
  // The connection is closed before any fork (an SQLite connection must not cross one).
  if (!o.registry.empty())
    if (auto registry = Registry::open(o.registry); !registry) return report_error(registry.error(), o.mark.json);
  std::vector<Job> jobs;
  for (std::size_t i = 0; i < all->size(); ++i)
    if (i % shard->second == shard->first) jobs.push_back((*all)[i]);
  // Largest files first, so that with -j N no worker is left with a big file after the others
  // ran dry (the results are reported in row order all the same).
  auto bytes = [](const Job& j) {
    std::error_code ec;
    const auto n = fs::file_size(j.input, ec);
    return ec ? std::uintmax_t(0) : n;
  };
  std::vector<std::uintmax_t> sizes(jobs.size());
  for (std::size_t i = 0; i < jobs.size(); ++i) sizes[i] = bytes(jobs[i]);
  std::vector<std::size_t> order(jobs.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return sizes[a] > sizes[b]; });

  // With a worker per core (or more), each worker has its core: a helper thread inside a worker
  // (README, KNOTMARK_THREADS) would only take time from another worker. An explicit
  // KNOTMARK_THREADS of the caller is left as it is.
  const bool one_core_each = o.jobs >= std::max(1u, std::thread::hardware_concurrency()) && !std::getenv("KNOTMARK_THREADS");
  const auto start = Clock::now();
  std::vector<std::pair<Job, Outcome>> results;
  std::map<pid_t, Running> running;
  std::size_t next = 0, failed = 0;
  while (next < jobs.size() || !running.empty()) {
    while (next < jobs.size() && running.size() < o.jobs) {
      // A worker must not inherit unflushed output: anything it writes to std::cerr would flush
      // the parent's pending std::cout lines a second time.
      std::cout.flush();
      std::fflush(nullptr);
      int fds[2];
      const pid_t parent = ::getpid();
      if (::pipe(fds) != 0) return report_error({Errc::internal, "cannot create a pipe"}, o.mark.json);
      const pid_t pid = ::fork();
      if (pid < 0) return report_error({Errc::internal, "cannot start a worker process"}, o.mark.json);
      if (pid == 0) {
        die_with_parent(parent);
        ::close(fds[0]);
        if (one_core_each) ::setenv("KNOTMARK_THREADS", "1", 1);
        const std::string line = encode(run_job(jobs[order[next]], o, *options, *key)) + "\n";
        [[maybe_unused]] auto written = ::write(fds[1], line.data(), line.size());
        ::_exit(0);
      }
      ::close(fds[1]);
      running[pid] = {jobs[order[next++]], fds[0], {}};
    }
    // Collect output until some worker closes its pipe, then reap it.
    std::vector<pollfd> polls;
    for (auto& [pid, r] : running) polls.push_back({r.fd, POLLIN, 0});
    ::poll(polls.data(), polls.size(), 1000);
    for (auto it = running.begin(); it != running.end();) {
      char buffer[4096];
      pollfd p{it->second.fd, POLLIN, 0};
      bool closed = false;
      while (::poll(&p, 1, 0) > 0) {
        const ssize_t n = ::read(it->second.fd, buffer, sizeof buffer);
        if (n <= 0) { closed = true; break; }
        it->second.output.append(buffer, std::size_t(n));
      }
      if (!closed) { ++it; continue; }
      int status = 0;
      ::waitpid(it->first, &status, 0);
      ::close(it->second.fd);
      Outcome outcome = decode(it->second.output, status);
      failed += outcome.code != exit_ok;
      if (json)
        print_json({{"row", it->second.job.row}, {"input", it->second.job.input}, {"output", it->second.job.output},
                    {"ok", outcome.code == exit_ok}, {"skipped", outcome.skipped}, {"exit_code", outcome.code},
                    {"message", outcome.message}, {"seconds", outcome.seconds}}, false);
      results.emplace_back(std::move(it->second.job), std::move(outcome));
      it = running.erase(it);
      if (!json) draw_progress(results.size(), jobs.size(), failed, start);
    }
  }
  if (!json && !jobs.empty()) std::fputc('\n', stderr);

  std::sort(results.begin(), results.end(), [](const auto& a, const auto& b) { return a.first.row < b.first.row; });
  int worst = exit_ok;
  std::size_t skipped = 0;
  std::ostream& table = json ? std::cerr : std::cout;
  table << std::left << std::setw(6) << "row" << std::setw(8) << "status" << std::setw(9) << "seconds" << "file / message\n";
  for (const auto& [job, outcome] : results) {
    worst = std::max(worst, outcome.code);
    skipped += outcome.skipped;
    table << std::setw(6) << job.row << std::setw(8) << (outcome.code ? "FAILED" : outcome.skipped ? "skipped" : "ok")
          << std::setw(9) << std::fixed << std::setprecision(2) << outcome.seconds << visible(job.input) << ": "
          << visible(outcome.message) << '\n';
  }
  table << results.size() << " files: " << results.size() - failed - skipped << " marked, " << skipped
        << " already done, " << failed << " failed\n";
  if (json)
    print_json({{"summary", true}, {"files", results.size()}, {"marked", results.size() - failed - skipped},
                {"skipped", skipped}, {"failed", failed}, {"exit_code", worst}}, false);
  return worst;
}

}  // namespace

void add_batch(CLI::App& app, Runner& run) {
  auto o = std::make_shared<BatchOptions>();
  CLI::App* cmd = app.add_subcommand("batch", "Mark many files in parallel worker processes");
  cmd->add_option("source", o->source, "Manifest CSV (input,output,message[,recipient]) or a folder of STEP files")
      ->required();
  cmd->add_option("--output-dir", o->output_dir, "Where marked files go: a folder source's outputs, and a manifest's "
                                                 "relative outputs; no output may lie outside it");
  cmd->add_option("--message", o->message, "Message for every file (folder source)");
  cmd->add_option("--recipient", o->recipient, "Recipient for every file (folder source)");
  cmd->add_option("--registry", o->registry, "Registry database to record covers and marks in");
  cmd->add_option("-j,--jobs", o->jobs, "Worker processes (default: the number of cores)")->check(CLI::Range(1u, 256u));
  cmd->add_option("--shard", o->shard, "I/N: take every N-th file starting at the I-th (0-based), "
                                       "so that N machines split one manifest");
  add_mark_flags(*cmd, o->mark, true);
  cmd->footer(std::string("Resumable: a file is skipped when its output provably carries its row's message (and,\n"
                          "with --registry, is recorded for its recipient). Refused before any work: two rows with\n"
                          "one output, and outputs that are the key, the registry, the manifest or an input.\n"
                          "Exits with the highest exit code among the files (0 when all succeeded).\n") +
              exit_codes_help);
  cmd->callback([o, &run] { run = [o] { return run_batch(*o); }; });
}

}  // namespace knotmark::app
