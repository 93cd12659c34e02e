// The last N samples of a long-running measurement (a ring), for median/p99 summaries of
// per-frame latencies on the host and in the simulator. Memory stays bounded however long the
// run; the quantile is exact over the samples kept. Not for the control path: it allocates
// while it fills and the quantile copies.
#pragma once

#include <algorithm>
#include <cstddef>
#include <vector>

namespace imp::rt {

/// The q-quantile (0 ≤ q ≤ 1, nearest rank below) of `values`; 0 when empty.
[[nodiscard]] inline double quantile(std::vector<double> values, double q) {
  if (values.empty()) return 0.0;
  const auto k = static_cast<std::size_t>(std::clamp(q, 0.0, 1.0) *
                                          static_cast<double>(values.size() - 1));
  std::nth_element(values.begin(), values.begin() + static_cast<std::ptrdiff_t>(k),
                   values.end());
  return values[k];
}

class RecentSamples {
 public:
  explicit RecentSamples(std::size_t capacity = 65536) : capacity_(std::max<std::size_t>(capacity, 1)) {}
  void add(double value) {
    if (values_.size() < capacity_) {
      values_.push_back(value);
    } else {
      values_[added_ % capacity_] = value;
    }
    ++added_;
  }
  [[nodiscard]] bool empty() const { return values_.empty(); }
  [[nodiscard]] std::size_t added() const { return added_; }  ///< all samples ever added
  [[nodiscard]] double quantile(double q) const { return rt::quantile(values_, q); }

 private:
  std::size_t capacity_;
  std::size_t added_ = 0;
  std::vector<double> values_;
};

}  // namespace imp::rt
