// nearest-rank percentiles: values the sample holds, at the ranks the definition gives
#include "cathlab/stats/percentiles.hpp"

#include <gtest/gtest.h>

#include <numeric>

namespace cathlab::stats {
namespace {

TEST(Percentiles, NearestRankOfOneToAHundred) {
  std::vector<double> v(100);
  std::iota(v.begin(), v.end(), 1.0);
  std::reverse(v.begin(), v.end());  // unsorted input
  const Percentiles p = percentiles(v);
  EXPECT_EQ(p.n, 100);
  EXPECT_EQ(p.p50, 50.0);  // ceil(0.5 * 100) = 50th smallest
  EXPECT_EQ(p.p99, 99.0);
  EXPECT_EQ(p.max, 100.0);
}

TEST(Percentiles, SmallSamplesGiveObservedValues) {
  EXPECT_EQ(percentiles({7.0}).p99, 7.0);
  const Percentiles p = percentiles({3.0, 1.0, 2.0});
  EXPECT_EQ(p.p50, 2.0);  // ceil(1.5) = 2nd
  EXPECT_EQ(p.p99, 3.0);  // fewer than 100 values: the maximum
  EXPECT_EQ(quantile({5.0, 1.0}, 0.0), 1.0);
  EXPECT_EQ(quantile({}, 0.5), 0.0);
  EXPECT_EQ(percentiles({}).n, 0);
}

TEST(Percentiles, TheP99OfAThousandIgnoresTheTenWorst) {
  std::vector<double> v(1000, 1.0);
  for (int i = 0; i < 10; ++i) v[static_cast<std::size_t>(i) * 97] = 100.0 + i;
  EXPECT_EQ(percentiles(v).p99, 1.0);  // the 990th smallest
  v[500] = 50.0;                       // an 11th outlier reaches it
  EXPECT_EQ(percentiles(v).p99, 50.0);
}

}  // namespace
}  // namespace cathlab::stats
