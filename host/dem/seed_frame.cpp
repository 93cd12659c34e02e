#include "host/dem/seed_frame.hpp"

namespace imp::dem {

DemStatus SeedAxisCarrier::advance(const Vec3& seed_normal, Vec3& x_axis) {
  const Vec3 from = started_ ? axis_ : reference_;
  if (!from.allFinite() || !seed_normal.allFinite()) return DemStatus::kBadSeedAxis;
  const double from_norm = from.norm();
  const double n_norm = seed_normal.norm();
  if (!(from_norm > 0.0) || !(n_norm > 0.0)) return DemStatus::kBadSeedAxis;
  const Vec3 n = seed_normal / n_norm;
  const Vec3 projected = from - n * n.dot(from);
  const double norm = projected.norm();
  if (!(norm >= 0.1 * from_norm)) return DemStatus::kBadSeedAxis;
  axis_ = projected / norm;
  started_ = true;
  x_axis = axis_;
  return DemStatus::kOk;
}

}  // namespace imp::dem
