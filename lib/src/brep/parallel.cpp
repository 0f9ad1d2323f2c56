#include "brep/parallel.h"

#include <algorithm>
#include <atomic>
#include <cctype>
#include <charconv>
#include <cstdlib>
#include <exception>
#include <fstream>
#include <mutex>
#include <string_view>
#include <thread>
#include <vector>

namespace knotmark::brep {
namespace {

/// Beyond any machine this runs on; a larger value is a typo rather than a wish.
constexpr std::size_t max_thread_cap = 1024;

std::mutex budget_mutex;
std::size_t helpers_running = 0;  // guarded by budget_mutex

std::size_t cores() { return std::max(1u, std::thread::hardware_concurrency()); }

}  // namespace

std::optional<std::size_t> parse_thread_cap(const char* value) {
  if (!value) return std::nullopt;
  std::string_view s(value);
  auto blank = [](char c) { return std::isspace(static_cast<unsigned char>(c)) != 0; };
  while (!s.empty() && blank(s.front())) s.remove_prefix(1);
  while (!s.empty() && blank(s.back())) s.remove_suffix(1);
  std::size_t n = 0;
  const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), n);
  if (s.empty() || ec != std::errc() || end != s.data() + s.size() || n < 1 || n > max_thread_cap) return std::nullopt;
  return n;
}

std::size_t idle_cores_of(std::size_t cores, double load_average, std::optional<std::size_t> others_running) {
  const double busy = others_running ? std::min(load_average, double(*others_running)) : load_average;
  const double idle = double(cores) - busy;
  return idle >= 1.0 ? std::size_t(idle) : 0;
}

namespace {

/// The threads runnable on the machine now, the caller's included: the fourth field of
/// /proc/loadavg ("running/total"). Nullopt where there is no such file.
std::optional<std::size_t> running_now() {
  std::ifstream in("/proc/loadavg");
  double one = 0, five = 0, fifteen = 0;
  std::size_t running = 0;
  char slash = 0;
  if (!(in >> one >> five >> fifteen >> running >> slash) || slash != '/') return std::nullopt;
  return running;
}

/// On a busy machine (or under `knotmark batch`, whose workers are processes) a second thread only
/// shares the same time slice and costs a few per cent in contention (measured: load 6–9 on two
/// cores, 4 % more CPU and no gain). `own_helpers`: this process's helpers now running, which
/// the runnable count holds besides the caller.
std::size_t idle_cores_now(std::size_t own_helpers) {
  double load = 0;
  if (::getloadavg(&load, 1) != 1) return 0;
  std::optional<std::size_t> others = running_now();
  if (others) *others = *others > 1 + own_helpers ? *others - 1 - own_helpers : 0;
  return idle_cores_of(cores(), load, others);
}

}  // namespace

std::size_t idle_cores() {
  const std::lock_guard<std::mutex> lock(budget_mutex);
  return idle_cores_now(helpers_running);
}

Helpers::Helpers(std::size_t wanted) {
  if (wanted == 0) return;
  // Read at every reservation, so that a test can switch modes with setenv between calls.
  const std::optional<std::size_t> cap = parse_thread_cap(std::getenv("KNOTMARK_THREADS"));
  // The caller's thread holds a core of its own: at most cores - 1 helpers without a cap.
  const std::lock_guard<std::mutex> lock(budget_mutex);
  const std::size_t limit = cap ? *cap - 1 : std::min(idle_cores_now(helpers_running), cores() - 1);
  count_ = std::min(wanted, limit > helpers_running ? limit - helpers_running : 0);
  helpers_running += count_;
}

Helpers::~Helpers() {
  if (count_ == 0) return;
  const std::lock_guard<std::mutex> lock(budget_mutex);
  helpers_running -= count_;
}

void run_parallel(std::size_t n, const std::function<void(std::size_t)>& task) {
  std::atomic<std::size_t> next{0};
  std::atomic<bool> failed{false};
  std::exception_ptr first_error;
  std::mutex error_mutex;
  auto work = [&] {
    for (std::size_t i; !failed && (i = next++) < n;) {
      try {
        task(i);
      } catch (...) {
        const std::lock_guard<std::mutex> lock(error_mutex);
        if (!first_error) first_error = std::current_exception();
        failed = true;
      }
    }
  };
  const Helpers helpers(n > 1 ? n - 1 : 0);
  std::vector<std::thread> threads;
  for (std::size_t t = 0; t < helpers.count(); ++t) threads.emplace_back(work);
  work();
  for (std::thread& t : threads) t.join();
  if (first_error) std::rethrow_exception(first_error);
}

}  // namespace knotmark::brep
