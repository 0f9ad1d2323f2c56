// knotmark batch (MANIFEST.csv | DIR): marks many files, each in its own worker process
// (OCCT 7.6's STEP translator is not thread-safe), resumably and shardably.
#include <poll.h>
#include <sys/wait.h>
#include <unistd.h>

#include <boost/tokenizer.hpp>

#include <algorithm>
#include <chrono>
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
#include "options.h"
#include "payload.h"

namespace knotmark::app {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

struct Job {
  std::size_t row = 0;  ///< 1-based manifest row (or file index)
  std::string input, output, message, recipient;
};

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

// Manifest rows: input,output,message,recipient (a header row naming them is skipped). Quoted
// fields follow RFC 4180 as Boost's escaped_list_separator reads them.
Result<std::vector<Job>> read_manifest(const fs::path& path) {
  std::ifstream in(path);
  if (!in) return fail(Errc::io_error, path.string() + ": cannot read the manifest");
  std::vector<Job> jobs;
  std::string line;
  std::size_t row = 0;
  const fs::path base = path.parent_path();
  auto resolve = [&](const std::string& p) { return fs::path(p).is_absolute() ? p : (base / p).string(); };
  while (std::getline(in, line)) {
    ++row;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty() || line[0] == '#') continue;
    std::vector<std::string> fields;
    try {
      boost::tokenizer<boost::escaped_list_separator<char>> tokens(line);
      fields.assign(tokens.begin(), tokens.end());
    } catch (const boost::escaped_list_error& e) {
      return fail(Errc::parse_error, path.string() + ": row " + std::to_string(row) + ": " + e.what());
    }
    if (row == 1 && !fields.empty() && fields[0] == "input") continue;
    if (fields.size() < 3 || fields.size() > 4)
      return fail(Errc::parse_error, path.string() + ": row " + std::to_string(row) +
                                         ": want input,output,message[,recipient]");
    jobs.push_back({row, resolve(fields[0]), resolve(fields[1]), fields[2], fields.size() > 3 ? fields[3] : ""});
  }
  return jobs;
}

Result<std::vector<Job>> jobs_for(const BatchOptions& o) {
  if (!fs::is_directory(o.source)) {
    if (!fs::exists(o.source)) return fail(Errc::io_error, o.source + ": no such manifest or folder");
    return read_manifest(o.source);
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

// Complete and verified: the output exists and the registry holds a mark with its hash, or
// (without a registry) the output carries the expected message for this input.
bool already_done(const Job& job, const BatchOptions& o, const MarkOptions& options, const SecretKey& key) {
  if (!fs::exists(job.output)) return false;
  if (!o.registry.empty()) {
    auto registry = Registry::open(o.registry);
    auto hash = file_hash(job.output);
    return registry && hash && registry->has_output(*hash).value_or(false);
  }
  auto suspect = Suspect::read(job.output);
  auto cover = suspect ? read_cover(job.input, options) : Result<Cover>(Unexpected(suspect.error()));
  auto extraction = cover ? extract(*suspect, *cover, key, options) : Result<Extraction>(Unexpected(cover.error()));
  return extraction && extraction->decoded.payload == std::vector<std::uint8_t>(job.message.begin(), job.message.end());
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
      if (::pipe(fds) != 0) return report_error({Errc::internal, "cannot create a pipe"}, o.mark.json);
      const pid_t pid = ::fork();
      if (pid < 0) return report_error({Errc::internal, "cannot start a worker process"}, o.mark.json);
      if (pid == 0) {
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
          << std::setw(9) << std::fixed << std::setprecision(2) << outcome.seconds << job.input << ": "
          << outcome.message << '\n';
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
  cmd->add_option("--output-dir", o->output_dir, "Where marked files go (folder source)");
  cmd->add_option("--message", o->message, "Message for every file (folder source)");
  cmd->add_option("--recipient", o->recipient, "Recipient for every file (folder source)");
  cmd->add_option("--registry", o->registry, "Registry database to record covers and marks in");
  cmd->add_option("-j,--jobs", o->jobs, "Worker processes (default: the number of cores)")->check(CLI::Range(1u, 256u));
  cmd->add_option("--shard", o->shard, "I/N: take every N-th file starting at the I-th (0-based), "
                                       "so that N machines split one manifest");
  add_mark_flags(*cmd, o->mark, true);
  cmd->footer(std::string("Resumable: files whose output is complete and verified are skipped.\n"
                          "Exits with the highest exit code among the files (0 when all succeeded).\n") +
              exit_codes_help);
  cmd->callback([o, &run] { run = [o] { return run_batch(*o); }; });
}

}  // namespace knotmark::app
