#pragma once
// Internal: how many threads the library's parallel parts may use (discovery's tasks, the check's
// two integral sides, embed's re-read beside its check). One policy for the whole process: a
// helper thread starts only on a core that other work leaves idle (idle_cores), and no more
// helpers run at once than KNOTMARK_THREADS allows. None of these parallel parts changes a result:
// each task writes its own place, so the thread count decides only the time.

#include <cstddef>
#include <functional>
#include <optional>

namespace knotmark::brep {

/// The cap that KNOTMARK_THREADS gives (threads per process, the caller's included): a whole
/// number from 1 (no helper threads) to 1024, surrounded by nothing but blanks. Nullopt for an
/// unset, empty or malformed value (then idle_cores() alone decides).
std::optional<std::size_t> parse_thread_cap(const char* value);

/// The cores that other work leaves idle: a core counts as busy only when both the last minute's
/// load average and the threads runnable now (besides the caller and this process's helpers)
/// say so. The average alone lags: after a previous process of a script has ended it still
/// counts that process for a minute, so a sequence of runs on an idle machine would never get
/// its second core; the runnable count alone would deny a helper for a momentary blip.
/// 0 when the load average cannot be read.
std::size_t idle_cores();

/// idle_cores' rule on given figures (others_running nullopt: the load average alone).
std::size_t idle_cores_of(std::size_t cores, double load_average, std::optional<std::size_t> others_running);

/// Helper threads reserved from the process's budget for one parallel section, returned when
/// it ends. Without KNOTMARK_THREADS the budget is the idle cores (idle_cores()) less the helpers
/// already running; with KNOTMARK_THREADS=N it is N - 1 less those, whatever the load (so a test
/// or a benchmark can force either mode). Thread-safe.
class Helpers {
 public:
  /// Reserves up to `wanted` helpers (possibly none).
  explicit Helpers(std::size_t wanted);
  ~Helpers();
  Helpers(const Helpers&) = delete;
  Helpers& operator=(const Helpers&) = delete;
  std::size_t count() const noexcept { return count_; }

 private:
  std::size_t count_ = 0;
};

/// Runs task(i) for every i in [0, n), each index once, on the caller's thread and on the helpers
/// the budget grants (at most n - 1); the first exception (Standard_Failure included) is rethrown
/// here after all stopped. The tasks must not share mutable state (OCCT 7.6 keeps evaluation
/// caches in the adaptors each task builds, not in shared geometry, and counts handle references
/// atomically), and must not run an OCCT STEP translation (OCCT 7.6's is not thread-safe).
void run_parallel(std::size_t n, const std::function<void(std::size_t)>& task);

}  // namespace knotmark::brep
