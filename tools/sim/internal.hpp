// Internal: small helpers the simulator's sources share (not part of imp_sim's interface).
#pragma once

#include <array>
#include <cstdint>

#include <Eigen/Core>

namespace imp::sim::detail {

/// SplitMix64 (Steele, Lea, Flood): advances `state` and returns the next 64 random bits; also
/// the usual way to seed a larger generator from one number.
inline std::uint64_t splitmix64(std::uint64_t& state) {
  std::uint64_t z = (state += 0x9E3779B97F4A7C15ull);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

/// A scenario triple as an Eigen vector.
inline Eigen::Vector3d vec(const std::array<double, 3>& a) { return {a[0], a[1], a[2]}; }

}  // namespace imp::sim::detail
