// Many independent two-view estimations on a pool of std::threads (the calibration
// stage runs hundreds of image pairs). Each problem carries its own points and
// options, seed included, and the estimators keep no state between calls (their
// scratch buffers are thread_local and overwritten), so outcome i depends on
// problems[i] only: bit-identical to estimate_two_view(problems[i]) whatever the
// thread count or the scheduling.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "radialinit/robust/estimate_two_view.h"

namespace radialinit {

struct TwoViewTask {
  Points2 x1, x2;
  TwoViewOptions options;
};

struct TwoViewOutcome {
  enum class Status { kDone, kFailed, kSkipped };
  Status status = Status::kSkipped;
  TwoViewResult result;    // meaningful when status == kDone
  double runtime_s = 0.0;  // wall time of this problem on its thread
  std::string error;       // what() of the exception the problem threw (kFailed)
};

// Threads used for `num_problems` problems: num_threads, or the hardware
// concurrency when num_threads <= 0, and never more than num_problems.
int resolve_num_threads(int num_threads, std::size_t num_problems);

// Runs estimate_two_view on every problem with resolve_num_threads(num_threads, n)
// threads taking the next unclaimed index in input order; the outcomes are in
// input order. An exception inside a problem is caught and stored in its outcome
// (kFailed); the problems not yet claimed at that point are not run (kSkipped).
// Since indices are claimed in increasing order, every problem before a failed
// one is run, so the lowest failed index is the same for every thread count.
std::vector<TwoViewOutcome> estimate_two_view_many(const std::vector<TwoViewTask>& problems, int num_threads);

}  // namespace radialinit
