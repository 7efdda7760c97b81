#include "radialinit/robust/estimate_two_view_many.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <exception>
#include <thread>

namespace radialinit {

int resolve_num_threads(int num_threads, std::size_t num_problems) {
  std::size_t n = num_threads > 0 ? static_cast<std::size_t>(num_threads)
                                  : static_cast<std::size_t>(std::max(1u, std::thread::hardware_concurrency()));
  n = std::min(n, num_problems);
  return static_cast<int>(std::max<std::size_t>(n, 1));
}

std::vector<TwoViewOutcome> estimate_two_view_many(const std::vector<TwoViewTask>& problems, int num_threads) {
  std::vector<TwoViewOutcome> out(problems.size());
  if (problems.empty()) return out;
  std::atomic<std::size_t> next{0};
  std::atomic<bool> failed{false};

  auto worker = [&]() {
    for (;;) {
      if (failed.load(std::memory_order_relaxed)) return;
      const std::size_t i = next.fetch_add(1);
      if (i >= problems.size()) return;
      TwoViewOutcome& o = out[i];  // each slot is written by one thread only
      const auto t0 = std::chrono::steady_clock::now();
      try {
        o.result = estimate_two_view(problems[i].x1, problems[i].x2, problems[i].options);
        o.status = TwoViewOutcome::Status::kDone;
      } catch (const std::exception& e) {
        o.status = TwoViewOutcome::Status::kFailed;
        o.error = e.what();
        failed.store(true);
      } catch (...) {
        o.status = TwoViewOutcome::Status::kFailed;
        o.error = "unknown exception";
        failed.store(true);
      }
      o.runtime_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    }
  };

  const int nt = resolve_num_threads(num_threads, problems.size());
  if (nt == 1) {
    worker();
    return out;
  }
  std::vector<std::thread> pool;
  pool.reserve(static_cast<std::size_t>(nt - 1));
  try {
    for (int t = 1; t < nt; ++t) pool.emplace_back(worker);
  } catch (...) {  // thread creation failed: finish with the threads we have
  }
  worker();  // the calling thread is one of the pool
  for (std::thread& th : pool) th.join();
  return out;
}

}  // namespace radialinit
