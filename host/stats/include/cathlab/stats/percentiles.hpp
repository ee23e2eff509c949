// percentiles — p50 / p99 / max of a sample (timings, iteration counts), by nearest rank: the
// q-quantile is the ceil(q n)-th smallest value, a value the sample holds (no interpolation), so
// a p99 over fewer than 100 values is its maximum and a reported figure was actually observed.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

namespace cathlab::stats {

struct Percentiles {
  std::int64_t n = 0;
  double p50 = 0.0, p99 = 0.0, max = 0.0;
};

// the q-quantile (q in [0, 1]) of a sorted, non-empty sample
inline double nearest_rank(const std::vector<double>& sorted, double q) {
  const auto k = static_cast<std::size_t>(std::ceil(q * static_cast<double>(sorted.size())));
  return sorted[std::min(sorted.size() - 1, k == 0 ? 0 : k - 1)];
}

// the q-quantile of an unsorted sample (copied); 0 for an empty one
inline double quantile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  return nearest_rank(v, q);
}

inline Percentiles percentiles(std::vector<double> v) {
  Percentiles p;
  p.n = static_cast<std::int64_t>(v.size());
  if (v.empty()) return p;
  std::sort(v.begin(), v.end());
  p.p50 = nearest_rank(v, 0.50);
  p.p99 = nearest_rank(v, 0.99);
  p.max = v.back();
  return p;
}

}  // namespace cathlab::stats
