// the triple buffer: the reader always gets a whole, newest-or-newer value, never a torn one
#include "cathlab/session/latest.hpp"

#include <atomic>
#include <thread>

#include <gtest/gtest.h>

namespace cathlab::session {
namespace {

struct Payload {
  long a = -1, b = -1, c = -1;  // written as (n, 2n, 3n): a torn read breaks the ratio
};

TEST(Latest, SingleThreadTakesOnlyNewValues) {
  Latest<Payload> l;
  EXPECT_FALSE(l.take());
  l.back() = {1, 2, 3};
  l.publish();
  l.back() = {2, 4, 6};
  l.publish();
  ASSERT_TRUE(l.take());
  EXPECT_EQ(l.front().a, 2);  // the older one was skipped
  EXPECT_FALSE(l.take());
  EXPECT_EQ(l.front().a, 2);  // still held
}

TEST(Latest, ConcurrentReaderSeesWholeMonotoneValues) {
  Latest<Payload> l;
  std::atomic<bool> done{false};
  std::atomic<long> seen{-1};
  constexpr long kN = 200000;
  std::thread w([&] {
    for (long n = 0; n < kN; ++n) {
      Payload& p = l.back();
      p.a = n;
      p.b = 2 * n;
      p.c = 3 * n;
      l.publish();
      // every 1000 values, let the reader catch up once so the two really interleave
      if (n % 1000 == 999) {
        while (seen.load() < n - 999) std::this_thread::yield();
      }
    }
    done = true;
  });
  long last = -1, torn = 0, backwards = 0, takes = 0;
  for (;;) {
    const bool finished = done.load();
    if (l.take()) {
      ++takes;
      const Payload& p = l.front();
      if (p.b != 2 * p.a || p.c != 3 * p.a) ++torn;
      if (p.a < last) ++backwards;
      last = p.a;
      seen.store(p.a);
    } else if (finished) {
      break;
    }
  }
  w.join();
  EXPECT_EQ(torn, 0);
  EXPECT_EQ(backwards, 0);
  EXPECT_GE(takes, kN / 1000);
  EXPECT_EQ(l.front().a, kN - 1);  // the last value is never lost
}

}  // namespace
}  // namespace cathlab::session
