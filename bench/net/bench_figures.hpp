#pragma once
// Small helpers the net benchmarks share: a figure from the environment, a percentile.

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <vector>

namespace wheg::bench {

// WHEG_BENCH_* settings: the number in the variable, or `fallback` when it is unset.
inline double number_from_env(const char* name, double fallback) {
  const char* text = std::getenv(name);
  return text ? std::atof(text) : fallback;
}

// The nearest-rank percentile (p in (0, 1]); NaN for no values.
inline double percentile(std::vector<double> values, double p) {
  if (values.empty()) return NAN;
  std::sort(values.begin(), values.end());
  const auto index =
      static_cast<std::size_t>(std::ceil(p * static_cast<double>(values.size()))) - 1;
  return values[std::min(index, values.size() - 1)];
}

}  // namespace wheg::bench
