#include "aben/util/parallel.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <numeric>
#include <stdexcept>
#include <thread>

#include "aben/util/enum_names.hpp"
#include "aben/util/worker_pair.hpp"

namespace aben::util {
namespace {

TEST(ParallelFor, VisitsEveryIndexOnceAndReportsEveryBlock) {
  for (const int threads : {1, 2, 4}) {
    for (const std::size_t block : {std::size_t{1}, std::size_t{7}, std::size_t{32}}) {
      std::vector<int> visits(1000, 0);
      std::size_t reported = 0;
      parallel_for(
          visits.size(), threads, [&](std::size_t i) { ++visits[i]; },
          [&](std::size_t done) { reported += done; }, block);
      EXPECT_EQ(std::accumulate(visits.begin(), visits.end(), 0), 1000)
          << threads << " threads, block " << block;
      EXPECT_EQ(*std::min_element(visits.begin(), visits.end()), 1);
      EXPECT_EQ(reported, visits.size());
    }
  }
  parallel_for(0, 2, [](std::size_t) { FAIL() << "no items, no calls"; });
}

TEST(ParallelFor, RethrowsTheFirstErrorAndStops) {
  std::atomic<int> calls{0};
  EXPECT_THROW(parallel_for(100000, 2,
                            [&](std::size_t i) {
                              ++calls;
                              if (i == 40) throw std::runtime_error("item 40");
                            }),
               std::runtime_error);
  EXPECT_LT(calls.load(), 100000);
}

TEST(BoundedQueue, CarriesItemsInOrderWhileTheProducerWaitsForRoom) {
  BoundedQueue<int> queue(2);
  std::thread producer([&] {
    for (int i = 0; i < 100; ++i) queue.push(i);
    queue.finish();
  });
  std::vector<int> got;
  for (int v; queue.pop(&v);) got.push_back(v);
  producer.join();
  ASSERT_EQ(got.size(), 100u);
  for (int i = 0; i < 100; ++i) EXPECT_EQ(got[static_cast<std::size_t>(i)], i);
  int v = 0;
  EXPECT_FALSE(queue.try_pop(&v));
}

TEST(BoundedQueue, CloseUnblocksAProducerOfAFullQueue) {
  BoundedQueue<int> queue(1);
  queue.push(1);
  std::thread producer([&] { queue.push(2); });  // blocks: the queue is full
  queue.close();
  producer.join();
  int v = 0;
  EXPECT_TRUE(queue.try_pop(&v));
  EXPECT_EQ(v, 1);
  EXPECT_FALSE(queue.pop(&v));  // closed: nothing more comes
}

TEST(WorkerPair, RunsBothHalvesAndRethrowsTheHelpersError) {
  WorkerPair pair;
  int a = 0, b = 0;
  pair.run([&] { a = 1; }, [&] { b = 2; });
  EXPECT_EQ(a + b, 3);
  EXPECT_THROW(pair.run([] {}, [] { throw std::runtime_error("helper"); }), std::runtime_error);
  pair.run([&] { a = 5; }, [&] { b = 6; });  // still usable
  EXPECT_EQ(a + b, 11);
}

enum class Colour { kRed, kGreen };

TEST(EnumName, ReadsTheTableAndFallsBackOutsideIt) {
  static constexpr const char* kNames[] = {"red", "green"};
  EXPECT_STREQ(enum_name(Colour::kGreen, kNames), "green");
  EXPECT_STREQ(enum_name(static_cast<Colour>(7), kNames), "?");
  EXPECT_STREQ(enum_name(static_cast<Colour>(7), kNames, "other"), "other");
}

}  // namespace
}  // namespace aben::util
