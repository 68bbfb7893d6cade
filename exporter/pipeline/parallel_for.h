// Internal to the pipeline: runs fn(i) for i in [0, n) on `threads` std::threads. Work is handed
// out one index at a time; results must be written to per-index slots, so the outcome does not
// depend on the thread count. The first exception or failed Status stops the remaining work.
#pragma once

#include <atomic>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

#include <opencv2/core.hpp>

#include "facet/exporter/status.h"

namespace facet::exporter {

inline Status parallel_for(long n, int threads, const std::string& step,
                           const std::function<Status(long)>& fn) {
  std::atomic<long> next{0};
  std::atomic<bool> stop{false};
  std::mutex m;
  Status first;
  auto worker = [&] {
    for (;;) {
      const long i = next.fetch_add(1);
      if (i >= n || stop.load()) return;
      Status st;
      try {
        st = fn(i);
      } catch (const cv::Exception& e) {
        st = Status::error(step, std::string("OpenCV: ") + e.what(), i);
      } catch (const std::exception& e) {
        st = Status::error(step, e.what(), i);
      }
      if (!st.ok()) {
        std::lock_guard<std::mutex> lock(m);
        if (first.ok()) first = st;
        stop = true;
      }
    }
  };
  std::vector<std::thread> pool;
  for (int t = 1; t < threads; ++t) pool.emplace_back(worker);
  worker();
  for (auto& t : pool) t.join();
  return first;
}

}  // namespace facet::exporter
