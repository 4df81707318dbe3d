// The threading layer (src/util/parallel.h): every index handed out exactly once, chunks no
// longer than the grain, the thread cap honoured, per-thread partials all visited. The test is
// compiled against whichever backend this build uses (oneTBB, or std::thread under TSan).
#include "util/parallel.h"

#include <gtest/gtest.h>

#include <atomic>
#include <cstdint>
#include <mutex>
#include <set>
#include <thread>
#include <vector>

namespace dasray {
namespace {

TEST(Parallel, EveryIndexIsVisitedExactlyOnceForAnyGrainAndThreadCount) {
  for (int threads : {0, 1, 2, 3, 7}) {
    for (int grain : {1, 2, 5, 64, 1000}) {
      const int begin = -13, end = 301;
      std::vector<std::atomic<int>> visits(std::size_t(end - begin));
      std::atomic<int> longest{0};
      parallel_ranges(begin, end, [&](int lo, int hi) {
        ASSERT_LT(lo, hi);
        int seen = longest.load();
        while (hi - lo > seen && !longest.compare_exchange_weak(seen, hi - lo)) {}
        for (int i = lo; i < hi; ++i) visits[std::size_t(i - begin)]++;
      }, threads, grain);
      for (std::size_t i = 0; i < visits.size(); ++i)
        ASSERT_EQ(visits[i].load(), 1) << "index " << int(i) + begin << ", threads " << threads << ", grain " << grain;
#if DASRAY_PARALLEL_STD
      EXPECT_LE(longest.load(), grain);  // TBB may hand out longer chunks; this backend may not
#endif
    }
  }
}

TEST(Parallel, AnEmptyOrReversedRangeCallsNothing) {
  int calls = 0;
  parallel_ranges(5, 5, [&](int, int) { ++calls; });
  parallel_ranges(std::int64_t(9), std::int64_t(2), [&](std::int64_t, std::int64_t) { ++calls; });
  parallel_for_each(std::size_t(3), std::size_t(3), [&](std::size_t) { ++calls; });
  EXPECT_EQ(calls, 0);
}

TEST(Parallel, NoMoreThreadsThanAskedForRunTheBody) {
  for (int threads : {1, 2}) {
    std::mutex mutex;
    std::set<std::thread::id> ids;
    parallel_ranges(0, 4000, [&](int, int) {
      std::lock_guard<std::mutex> lock(mutex);
      ids.insert(std::this_thread::get_id());
    }, threads);
    EXPECT_LE(int(ids.size()), threads);
  }
}

TEST(Parallel, PerThreadPartialsSumToTheSerialTotal) {
  PerThread<std::int64_t> partial;
  parallel_for_each(std::int64_t(0), std::int64_t(100000), [&](std::int64_t i) { partial.local() += i; });
  std::int64_t total = 0;
  int slots = 0;
  partial.for_each([&](std::int64_t v) { total += v; ++slots; });
  EXPECT_EQ(total, std::int64_t(100000) * 99999 / 2);
  EXPECT_GE(slots, 1);
  EXPECT_LE(slots, resolve_thread_count(0) + 1);  // the calling thread may join the workers
}

}  // namespace
}  // namespace dasray
