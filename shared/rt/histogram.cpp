#include "shared/rt/histogram.hpp"

#include <algorithm>
#include <cmath>

namespace imp::rt {
namespace {

// Upper edges of the geometric buckets, computed once.
struct Edges {
  std::array<std::int64_t, Histogram::kBuckets> upper{};
  Edges() {
    for (int i = 0; i < Histogram::kLinearUs; ++i) upper[static_cast<std::size_t>(i)] = (i + 1) * 1000LL;
    double edge = Histogram::kLinearUs * 1000.0;
    for (int i = Histogram::kLinearUs; i < Histogram::kBuckets; ++i) {
      edge *= 1.25;
      upper[static_cast<std::size_t>(i)] = static_cast<std::int64_t>(edge);
    }
    upper[Histogram::kBuckets - 1] = INT64_MAX;
  }
};
const Edges& edges() {
  static const Edges e;
  return e;
}
[[maybe_unused]] const Edges& g_edges = edges();  // built before any real-time use

}  // namespace

int Histogram::bucket_of(std::int64_t ns) {
  if (ns < kLinearUs * 1000LL) return static_cast<int>(ns / 1000);
  const auto& up = edges().upper;
  return static_cast<int>(std::lower_bound(up.begin() + kLinearUs, up.end(), ns + 1) - up.begin());
}

void Histogram::record(std::int64_t ns) {
  ns = std::max<std::int64_t>(ns, 0);
  ++buckets_[static_cast<std::size_t>(std::min(bucket_of(ns), kBuckets - 1))];
  ++count_;
  sum_ns_ += static_cast<double>(ns);
  max_ns_ = std::max(max_ns_, ns);
  min_ns_ = std::min(min_ns_, ns);
}

std::int64_t Histogram::bucket_upper_ns(int i) { return edges().upper[static_cast<std::size_t>(i)]; }

std::int64_t Histogram::quantile_ns(double q) const {
  if (count_ == 0) return 0;
  if (q >= 1.0) return max_ns_;
  const auto rank = static_cast<std::uint64_t>(std::ceil(std::clamp(q, 0.0, 1.0) * static_cast<double>(count_)));
  std::uint64_t seen = 0;
  for (int i = 0; i < kBuckets; ++i) {
    seen += buckets_[static_cast<std::size_t>(i)];
    if (seen >= std::max<std::uint64_t>(rank, 1)) return std::min(bucket_upper_ns(i), max_ns_);
  }
  return max_ns_;
}

void Histogram::merge(const Histogram& o) {
  for (std::size_t i = 0; i < buckets_.size(); ++i) buckets_[i] += o.buckets_[i];
  count_ += o.count_;
  sum_ns_ += o.sum_ns_;
  max_ns_ = std::max(max_ns_, o.max_ns_);
  min_ns_ = std::min(min_ns_, o.min_ns_);
}

}  // namespace imp::rt
