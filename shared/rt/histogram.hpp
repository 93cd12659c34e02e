// Fixed-bucket latency histogram for per-tick timing (wake-up latency, compute time).
//
// Buckets are 1 µs wide up to kLinearUs, then grow geometrically (×1.25) up to about 1 s;
// percentiles are read back as the upper edge of the bucket that holds them, so they are exact
// to the bucket width (1 µs below 1 ms). Recording is O(1) and allocation-free.
#pragma once

#include <array>
#include <cstdint>

namespace imp::rt {

class Histogram {
 public:
  static constexpr int kLinearUs = 1000;
  static constexpr int kBuckets = kLinearUs + 64;

  /// Adds one sample [ns]; negative samples count as 0. @note real-time safe
  void record(std::int64_t ns);

  [[nodiscard]] std::uint64_t count() const { return count_; }
  [[nodiscard]] std::int64_t max_ns() const { return max_ns_; }
  [[nodiscard]] std::int64_t min_ns() const { return count_ ? min_ns_ : 0; }
  [[nodiscard]] double mean_ns() const { return count_ ? sum_ns_ / static_cast<double>(count_) : 0; }
  /// The q-quantile (0 ≤ q ≤ 1) [ns], as the upper edge of its bucket; the exact max for q = 1.
  [[nodiscard]] std::int64_t quantile_ns(double q) const;
  /// Upper edge of bucket i [ns].
  [[nodiscard]] static std::int64_t bucket_upper_ns(int i);
  [[nodiscard]] std::uint64_t bucket(int i) const { return buckets_[static_cast<std::size_t>(i)]; }
  void merge(const Histogram& other);
  void reset() { *this = Histogram(); }

 private:
  static int bucket_of(std::int64_t ns);

  std::array<std::uint64_t, kBuckets> buckets_{};
  std::uint64_t count_ = 0;
  double sum_ns_ = 0;
  std::int64_t max_ns_ = 0;
  std::int64_t min_ns_ = INT64_MAX;
};

}  // namespace imp::rt
