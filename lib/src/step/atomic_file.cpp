#include "step/atomic_file.h"

#include <fcntl.h>
#include <signal.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cctype>
#include <cerrno>
#include <charconv>
#include <cstring>
#include <fstream>
#include <string>
#include <vector>

namespace knotmark::step {
namespace {

namespace fs = std::filesystem;

std::string errno_text() { return std::strerror(errno); }

/// True if both paths name the same existing file (also through links or different spellings).
bool same_file(const fs::path& a, const fs::path& b) {
  std::error_code ec;
  return !a.empty() && !b.empty() && fs::equivalent(a, b, ec) && !ec;
}

/// The file types an output must never replace, for the refusal's wording.
const char* special_type(mode_t mode) {
  if (S_ISDIR(mode)) return "a directory";
  if (S_ISFIFO(mode)) return "a FIFO";
  if (S_ISCHR(mode) || S_ISBLK(mode)) return "a device";
  if (S_ISSOCK(mode)) return "a socket";
  return S_ISREG(mode) ? nullptr : "not a regular file";
}

/// Whether a regular file is empty or starts like ISO 10303-21 (after a BOM and white space).
bool empty_or_step(const fs::path& path) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0) return false;
  char head[256];
  const ssize_t n = ::read(fd, head, sizeof head);
  ::close(fd);
  if (n < 0) return false;
  std::string_view text(head, std::size_t(n));
  if (text.starts_with("\xEF\xBB\xBF")) text.remove_prefix(3);
  while (!text.empty() && std::strchr(" \t\r\n", text.front())) text.remove_prefix(1);
  return n == 0 || text.starts_with("ISO-10303-21");
}

/// This host's name reduced to [A-Za-z0-9.-], so that temporary names from hosts sharing a folder
/// (NFS) differ and a process is only ever judged dead by its own host.
std::string host_tag() {
  char name[256] = {};
  if (::gethostname(name, sizeof name - 1) != 0) return "host";
  std::string tag;
  for (const char* c = name; *c && tag.size() < 64; ++c)
    tag += (std::isalnum(static_cast<unsigned char>(*c)) || *c == '.' || *c == '-') ? *c : '_';
  return tag.empty() ? "host" : tag;
}

/// ".knotmark-HOST-": every temporary or scratch file starts so, then "PID-".
std::string temp_prefix() { return ".knotmark-" + host_tag() + "-"; }

/// Removes the temporary files of knotmark processes of this host that no longer run (killed
/// between creating and renaming their output). Best effort: failures are ignored.
void remove_stale_temporaries(const fs::path& folder) {
  const std::string prefix = temp_prefix();
  std::error_code ec;
  for (fs::directory_iterator it(folder, ec), end; !ec && it != end; it.increment(ec)) {
    const std::string name = it->path().filename().string();
    if (!name.starts_with(prefix)) continue;
    pid_t pid = 0;
    const char* digits = name.data() + prefix.size();
    const auto [rest, err] = std::from_chars(digits, name.data() + name.size(), pid);
    if (err != std::errc() || rest == digits || *rest != '-' || pid <= 0 || pid == ::getpid()) continue;
    if (::kill(pid, 0) == 0 || errno != ESRCH) continue;  // alive, or not ours to judge
    std::error_code ignored;
    if (it->is_regular_file(ignored)) fs::remove(it->path(), ignored);
  }
}

/// The process umask, read without changing it (umask() would set it, racing other threads).
mode_t current_umask() {
  std::ifstream status("/proc/self/status");
  std::string line;
  while (std::getline(status, line))
    if (line.starts_with("Umask:")) return mode_t(std::stoul(line.substr(6), nullptr, 8));
  return 022;
}

/// Removes the temporary file unless released; the guard makes every early return clean.
class TempFile {
 public:
  TempFile(int fd, std::string path) : fd_(fd), path_(std::move(path)) {}
  TempFile(const TempFile&) = delete;
  TempFile& operator=(const TempFile&) = delete;
  ~TempFile() {
    if (fd_ >= 0) ::close(fd_);
    if (!path_.empty()) ::unlink(path_.c_str());
  }
  int fd() const noexcept { return fd_; }
  const std::string& path() const noexcept { return path_; }
  int close() noexcept {
    const int rc = ::close(fd_);
    fd_ = -1;
    return rc;
  }
  void release() noexcept { path_.clear(); }

 private:
  int fd_;
  std::string path_;
};

}  // namespace

Result<void> check_output_target(const fs::path& target, const AtomicWriteOptions& options) {
  if (target.empty()) return fail(Errc::invalid_argument, "no output path given");
  struct stat st {};
  const bool exists = ::stat(target.c_str(), &st) == 0;
  if (exists) {
    if (const char* type = special_type(st.st_mode))
      return fail(Errc::invalid_argument, "output " + target.string() + " is " + type + ", not a file to replace");
  }
  if (same_file(target, options.input) && !options.replace_input)
    return fail(Errc::invalid_argument, "output is the input file " + target.string() + " (replacing in place was not asked for)");
  for (const ProtectedFile& kept : options.protected_files)
    if (same_file(target, kept.path))
      return fail(Errc::invalid_argument, "output " + target.string() + " is the " + kept.what + " " +
                                              kept.path.string() + "; it is never overwritten");
  if (exists && !same_file(target, options.input) && !empty_or_step(target))
    return fail(Errc::invalid_argument, "output " + target.string() +
                                            " exists and is not a STEP file; refusing to replace it");
  return {};
}

fs::path scratch_path(const fs::path& folder, std::string_view suffix) {
  return folder / (temp_prefix() + std::to_string(::getpid()) + "-" + std::string(suffix));
}

Result<void> write_file_atomically(const fs::path& target, std::string_view bytes, const AtomicWriteOptions& options) {
  if (auto ok = check_output_target(target, options); !ok) return ok;
  std::error_code ec;
  const fs::path absolute = fs::absolute(target, ec);
  if (ec) return fail(Errc::io_error, "cannot resolve " + target.string() + ": " + ec.message());
  const fs::path folder = absolute.parent_path();
  if (!fs::is_directory(folder, ec)) return fail(Errc::io_error, "output folder does not exist: " + folder.string());
  remove_stale_temporaries(folder);

  // mkstemp in the target folder, so that rename() stays on one file system and is atomic; the
  // name is short whatever the target's (a 255-byte file name stays legal).
  std::string pattern = scratch_path(folder, "XXXXXX").string();
  std::vector<char> name(pattern.begin(), pattern.end());
  name.push_back('\0');
  const int fd = ::mkstemp(name.data());
  if (fd < 0) return fail(Errc::write_failed, "cannot create a temporary file in " + folder.string() + ": " + errno_text());
  TempFile temp(fd, name.data());

  // mkstemp creates 0600; widen to the umask's mode, with no read bit that the input (or the file
  // replaced) lacks, so that marking never exposes a part more than its original. Write bits
  // follow the umask only: a read-only original still gives a copy its owner can write.
  mode_t mode = 0666 & ~current_umask();
  struct stat st {};
  if (!options.input.empty() && ::stat(options.input.c_str(), &st) == 0) mode &= ~(0444 & ~st.st_mode);
  if (::stat(absolute.c_str(), &st) == 0) mode &= ~(0444 & ~st.st_mode);
  if (::fchmod(temp.fd(), mode) != 0) return fail(Errc::write_failed, "cannot set the mode of " + temp.path() + ": " + errno_text());

  std::size_t done = 0;
  while (done < bytes.size()) {
    const ssize_t n = ::write(temp.fd(), bytes.data() + done, bytes.size() - done);
    if (n < 0) {
      if (errno == EINTR) continue;
      return fail(Errc::write_failed, "cannot write " + temp.path() + ": " + errno_text());
    }
    done += static_cast<std::size_t>(n);
  }
  if (::fsync(temp.fd()) != 0) return fail(Errc::write_failed, "cannot flush " + temp.path() + ": " + errno_text());
  if (temp.close() != 0) return fail(Errc::write_failed, "cannot close " + temp.path() + ": " + errno_text());
  // The target is checked again right before the rename: it may have been replaced meanwhile.
  if (auto ok = check_output_target(target, options); !ok) return ok;
  if (::rename(temp.path().c_str(), absolute.c_str()) != 0)
    return fail(Errc::write_failed, "cannot rename the temporary file onto " + target.string() + ": " + errno_text());
  temp.release();
  // Make the rename itself durable; a failure here does not undo the written file.
  if (const int dir = ::open(folder.c_str(), O_RDONLY | O_DIRECTORY); dir >= 0) {
    ::fsync(dir);
    ::close(dir);
  }
  return {};
}

}  // namespace knotmark::step
