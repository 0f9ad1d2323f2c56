// The thread policy (brep/parallel.h): KNOTMARK_THREADS parsing, the helper budget it caps, and
// run_parallel running every task exactly once whatever the budget.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <optional>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "brep/parallel.h"

namespace knotmark::brep {
namespace {

/// Sets KNOTMARK_THREADS for one test and restores what was there before.
class ThreadCap {
 public:
  explicit ThreadCap(const char* value) {
    if (const char* old = std::getenv("KNOTMARK_THREADS")) old_ = old;
    if (value) ::setenv("KNOTMARK_THREADS", value, 1);
    else ::unsetenv("KNOTMARK_THREADS");
  }
  ~ThreadCap() {
    if (old_) ::setenv("KNOTMARK_THREADS", old_->c_str(), 1);
    else ::unsetenv("KNOTMARK_THREADS");
  }

 private:
  std::optional<std::string> old_;
};

TEST(ThreadCapParsing, AcceptsWholeNumbersFromOne) {
  EXPECT_EQ(parse_thread_cap("1"), 1u);
  EXPECT_EQ(parse_thread_cap("2"), 2u);
  EXPECT_EQ(parse_thread_cap(" 8 "), 8u);
  EXPECT_EQ(parse_thread_cap("1024"), 1024u);
}

TEST(ThreadCapParsing, IgnoresWhatIsNoCap) {
  for (const char* v : {"", "   ", "0", "-1", "+2", "2.5", "2x", "x2", "1 2", "1025", "99999999999999999999999"})
    EXPECT_EQ(parse_thread_cap(v), std::nullopt) << "'" << v << "'";
  EXPECT_EQ(parse_thread_cap(nullptr), std::nullopt);
}

TEST(HelperBudget, OneThreadMeansNoHelper) {
  const ThreadCap cap("1");
  const Helpers h(4);
  EXPECT_EQ(h.count(), 0u);
}

TEST(HelperBudget, CapCountsTheCallerAndHelpersAlreadyRunning) {
  const ThreadCap cap("3");  // the caller and two helpers, whatever the load
  const Helpers none(0);
  EXPECT_EQ(none.count(), 0u);
  {
    const Helpers first(1);
    EXPECT_EQ(first.count(), 1u);
    const Helpers second(5);
    EXPECT_EQ(second.count(), 1u);  // one left of the two
    const Helpers third(1);
    EXPECT_EQ(third.count(), 0u);
  }
  const Helpers again(5);  // all returned
  EXPECT_EQ(again.count(), 2u);
}

TEST(HelperBudget, ACoreIsBusyOnlyWhenTheAverageAndThePresentBothSaySo) {
  // A script's previous run still weighs in the minute's average; nothing runs now: idle.
  EXPECT_EQ(idle_cores_of(2, 1.05, 0), 2u);
  // Other work runs now, but the average says the cores were free: a blip, the average decides.
  EXPECT_EQ(idle_cores_of(2, 0.2, 3), 1u);
  // Both busy: no helper; one core's worth of other work leaves the other core.
  EXPECT_EQ(idle_cores_of(2, 6.5, 7), 0u);
  EXPECT_EQ(idle_cores_of(2, 1.4, 1), 1u);
  EXPECT_EQ(idle_cores_of(2, 1.4, 2), 0u);
  // Without the runnable count, the average alone.
  EXPECT_EQ(idle_cores_of(2, 1.05, std::nullopt), 0u);
  EXPECT_EQ(idle_cores_of(8, 2.5, std::nullopt), 5u);
}

TEST(HelperBudget, WithoutCapNeverMoreThanTheOtherCores) {
  const ThreadCap cap(nullptr);
  EXPECT_LE(idle_cores(), std::max(1u, std::thread::hardware_concurrency()));
  const Helpers h(1000);  // (not compared with idle_cores(): the load average moves under it)
  EXPECT_LT(h.count(), std::max(1u, std::thread::hardware_concurrency()));
}

TEST(RunParallel, EveryTaskOnceWhateverTheCap) {
  for (const char* value : {"1", "2", "4"}) {
    SCOPED_TRACE(std::string("KNOTMARK_THREADS=") + value);
    const ThreadCap cap(value);
    std::vector<int> runs(1000, 0);
    run_parallel(runs.size(), [&](std::size_t i) { ++runs[i]; });  // each index is its own place
    EXPECT_EQ(std::count(runs.begin(), runs.end(), 1), 1000);
  }
}

TEST(RunParallel, RethrowsTheFirstFailureAfterAllStopped) {
  const ThreadCap cap("2");
  EXPECT_THROW(run_parallel(100, [](std::size_t i) { if (i == 7) throw std::runtime_error("task 7"); }), std::runtime_error);
  // The budget is returned after a failure too.
  const Helpers h(1);
  EXPECT_EQ(h.count(), 1u);
}

}  // namespace
}  // namespace knotmark::brep
