#include "host/camera/mask.hpp"

#include <algorithm>
#include <stdexcept>
#include <string>

namespace imp::host {

void Mask::reshape(int new_width, int new_height, std::uint8_t value) {
  if (new_width < 0 || new_height < 0) {
    throw std::invalid_argument("Mask::reshape: negative size " + std::to_string(new_width) + "x" +
                                std::to_string(new_height));
  }
  width = new_width;
  height = new_height;
  data.assign(static_cast<std::size_t>(width) * static_cast<std::size_t>(height), value);
}

std::size_t Mask::count() const {
  return static_cast<std::size_t>(
      std::count_if(data.begin(), data.end(), [](std::uint8_t m) { return m != 0; }));
}

double intersection_over_union(const Mask& a, const Mask& b) {
  if (a.width != b.width || a.height != b.height || a.data.size() != b.data.size()) {
    throw std::invalid_argument("intersection_over_union: mask sizes differ (" +
                                std::to_string(a.width) + "x" + std::to_string(a.height) +
                                " vs " + std::to_string(b.width) + "x" +
                                std::to_string(b.height) + ")");
  }
  std::size_t inter = 0;
  std::size_t uni = 0;
  for (std::size_t i = 0; i < a.data.size(); ++i) {
    const bool in_a = a.data[i] != 0;
    const bool in_b = b.data[i] != 0;
    inter += static_cast<std::size_t>(in_a && in_b);
    uni += static_cast<std::size_t>(in_a || in_b);
  }
  return uni == 0 ? 1.0 : static_cast<double>(inter) / static_cast<double>(uni);
}

}  // namespace imp::host
