#include "run.h"

#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <fstream>
#include <random>
#include <sstream>
#include <stdexcept>

namespace knotmark::testing {

namespace fs = std::filesystem;

Ran program(const std::string& path, const std::vector<std::string>& args) {
  // stdout and stderr go to temporary files, so that neither pipe can fill up and block.
  TempDir dir;
  const std::string out_path = (dir / "out").string(), err_path = (dir / "err").string();
  const pid_t pid = ::fork();
  if (pid < 0) throw std::runtime_error("fork failed");
  if (pid == 0) {
    const int out = ::open(out_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0600);
    const int err = ::open(err_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0600);
    const int null = ::open("/dev/null", O_RDONLY);
    ::dup2(out, 1);
    ::dup2(err, 2);
    ::dup2(null, 0);
    std::vector<char*> argv{const_cast<char*>(path.c_str())};
    for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    ::execv(path.c_str(), argv.data());
    ::_exit(127);
  }
  int status = 0;
  ::waitpid(pid, &status, 0);
  Ran run;
  run.code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  run.out = read_text(out_path);
  run.err = read_text(err_path);
  return run;
}

Ran knotmark(const std::vector<std::string>& args) { return program(KNOTMARK_CLI, args); }

int spawn_knotmark(const std::vector<std::string>& args) {
  const pid_t pid = ::fork();
  if (pid < 0) throw std::runtime_error("fork failed");
  if (pid == 0) {
    ::setpgid(0, 0);
    const int null = ::open("/dev/null", O_RDWR);
    ::dup2(null, 0);
    ::dup2(null, 1);
    ::dup2(null, 2);
    std::vector<char*> argv{const_cast<char*>(KNOTMARK_CLI)};
    for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    ::execv(KNOTMARK_CLI, argv.data());
    ::_exit(127);
  }
  ::setpgid(pid, pid);
  return pid;
}

void kill_group(int pid) {
  ::kill(-pid, SIGKILL);
  int status = 0;
  ::waitpid(pid, &status, 0);
}

const fs::path& sample_model() {
  static TempDir dir;
  static const fs::path path = [] {
    const fs::path p = dir / "duct.step";
    const Ran r = program(KNOTMARK_SAMPLE_MODEL, {p.string()});
    if (r.code != 0) throw std::runtime_error("sample model generation failed: " + r.err);
    return p;
  }();
  return path;
}

fs::path corpus_dir() { return KNOTMARK_CORPUS_DIR; }

std::string read_text(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

}  // namespace knotmark::testing
