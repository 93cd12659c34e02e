// A binary image mask (object / not object) aligned with an RgbdFrame's pixels.
//
// Storage is one byte per pixel, row-major, 0 = not the object, anything else = the object (the
// producers in this project write 255 so a mask saved as an image is visible). Plain std::vector
// storage keeps OpenCV out of this header; reshape() keeps the capacity, so a mask reused frame
// after frame stops allocating once it has seen the largest image.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

namespace imp::host {

struct Mask {
  static constexpr std::uint8_t kObject = 255;
  static constexpr std::uint8_t kBackground = 0;

  int width = 0;
  int height = 0;
  std::vector<std::uint8_t> data;  ///< width*height, row-major, 0 or kObject

  /// Sets the size and fills with `value`, reusing the existing storage when large enough.
  void reshape(int new_width, int new_height, std::uint8_t value = kBackground);

  [[nodiscard]] std::size_t index(int u, int v) const {
    return static_cast<std::size_t>(v) * static_cast<std::size_t>(width) +
           static_cast<std::size_t>(u);
  }
  [[nodiscard]] bool at(int u, int v) const { return data[index(u, v)] != 0; }
  [[nodiscard]] bool empty() const { return width == 0 || height == 0; }
  /// Number of object pixels.
  [[nodiscard]] std::size_t count() const;
};

/// |a ∩ b| / |a ∪ b| over the object pixels; 1 when both are empty.
/// @throws std::invalid_argument when the sizes differ.
[[nodiscard]] double intersection_over_union(const Mask& a, const Mask& b);

}  // namespace imp::host
