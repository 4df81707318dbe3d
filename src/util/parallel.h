#pragma once
// The library's one door to threads: every parallel loop goes through parallel_ranges() and
// every per-thread accumulator through PerThread, so the threading backend is chosen here.
//
// Two backends:
//  - oneTBB (the default): work stealing, a task arena to cap the thread count.
//  - plain std::thread (DASRAY_PARALLEL_STD, set by the tsan preset): Debian's libtbb is not
//    built with ThreadSanitizer, so TSan cannot see the synchronisation inside its scheduler and
//    reports its recycled task memory as races. With std::thread and std::atomic every
//    happens-before edge is visible to TSan, so the tsan preset checks our loop bodies instead
//    of hiding them behind suppressions.
// Both hand out disjoint chunks of the index range and return after every chunk is done; the
// results never depend on which thread ran which chunk (callers write disjoint outputs or
// reduce per-thread partials in a fixed order).

#include <algorithm>
#include <atomic>
#include <cstdint>
#include <thread>

#if DASRAY_PARALLEL_STD
#include <deque>
#include <mutex>
#include <utility>
#include <vector>
#else
#include <tbb/blocked_range.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>
#endif

namespace dasray {

// 0 or less means "every hardware thread".
inline int resolve_thread_count(int threads) {
  return threads > 0 ? threads : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
}

// Calls body(lo, hi) for disjoint [lo, hi) covering [begin, end), on up to `threads` threads
// (0: all), and returns when all are done. `grain` is the chunk length aimed at: the std
// backend hands out exactly that (the last chunk shorter); TBB splits no finer than about
// grain / 2 and may hand out longer chunks when its partitioner sees no idle thread.
template <class Index, class Body>
void parallel_ranges(Index begin, Index end, Body&& body, int threads = 0, Index grain = 1) {
  if (end <= begin) return;
  grain = std::max<Index>(grain, 1);
#if DASRAY_PARALLEL_STD
  const int workers = std::max(1, std::min<int>(resolve_thread_count(threads),
                                                static_cast<int>((end - begin + grain - 1) / grain)));
  std::atomic<Index> next{begin};
  auto drain = [&] {
    for (Index lo = next.fetch_add(grain); lo < end; lo = next.fetch_add(grain)) body(lo, std::min<Index>(lo + grain, end));
  };
  std::vector<std::thread> pool;
  pool.reserve(std::size_t(workers - 1));
  for (int w = 1; w < workers; ++w) pool.emplace_back(drain);
  drain();
  for (std::thread& t : pool) t.join();
#else
  auto run = [&] {
    tbb::parallel_for(tbb::blocked_range<Index>(begin, end, grain),
                      [&](const tbb::blocked_range<Index>& r) { body(r.begin(), r.end()); });
  };
  if (threads > 0) {
    tbb::task_arena arena(threads);
    arena.execute(run);
  } else {
    run();
  }
#endif
}

// Calls body(i) for every i in [begin, end), in parallel.
template <class Index, class Body>
void parallel_for_each(Index begin, Index end, Body&& body, Index grain = 1) {
  parallel_ranges(begin, end, [&](Index lo, Index hi) {
    for (Index i = lo; i < hi; ++i) body(i);
  }, 0, grain);
}

// One default-constructed T per thread that asks for it (local()), visited afterwards by
// for_each() once the parallel loop has returned.
template <class T>
class PerThread {
 public:
  T& local() {
#if DASRAY_PARALLEL_STD
    const std::thread::id me = std::this_thread::get_id();
    std::lock_guard<std::mutex> lock(mutex_);
    for (auto& [id, value] : slots_)
      if (id == me) return value;
    return slots_.emplace_back(me, T{}).second;
#else
    return slots_.local();
#endif
  }

  template <class Fn>
  void for_each(Fn&& fn) const {
#if DASRAY_PARALLEL_STD
    for (const auto& slot : slots_) fn(slot.second);
#else
    for (const T& value : slots_) fn(value);
#endif
  }

 private:
#if DASRAY_PARALLEL_STD
  std::mutex mutex_;
  std::deque<std::pair<std::thread::id, T>> slots_;  // a deque: references stay valid as it grows
#else
  tbb::enumerable_thread_specific<T> slots_;
#endif
};

}  // namespace dasray
