#include "host/camera/camera_model_config.hpp"

#include <array>
#include <charconv>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <system_error>
#include <vector>

namespace imp::host {
namespace {

constexpr double kRotationTolerance = 1e-6;
constexpr double kUnset = std::numeric_limits<double>::quiet_NaN();

// Shortest decimal text that parses back to exactly `v`, spelled as a TOML float.
std::string exact_number(double v) {
  std::array<char, 64> buf{};
  const auto [end, ec] = std::to_chars(buf.data(), buf.data() + buf.size(), v);
  if (ec != std::errc()) throw std::logic_error("camera_model_to_toml: cannot format a number");
  std::string s(buf.data(), end);
  if (s.find_first_of(".eEn") == std::string::npos) s += ".0";
  return s;
}

// A config::Section that writes TOML with exact numbers (the generic writer rounds to 12 digits,
// which is fine for hand-written files but not for a bit-exact recording round trip).
class ExactTomlWriter final : public config::Section {
 public:
  explicit ExactTomlWriter(std::string header = {}) : header_(std::move(header)) {}

  void number(std::string_view key, double& value, config::Range, std::string_view unit,
              std::string_view doc) override {
    line(key, exact_number(value), doc, unit);
  }
  void integer(std::string_view key, std::int64_t& value, config::IntRange,
               std::string_view doc) override {
    line(key, std::to_string(value), doc, "");
  }
  void boolean(std::string_view key, bool& value, std::string_view doc) override {
    line(key, value ? "true" : "false", doc, "");
  }
  void string(std::string_view key, std::string&, std::string_view, bool) override {
    unsupported(key);
  }
  void choice(std::string_view key, std::string&, std::span<const std::string_view>,
              std::string_view) override {
    unsupported(key);
  }
  void numbers(std::string_view key, std::span<double> values, config::Range,
               std::string_view unit, std::string_view doc) override {
    std::string s = "[";
    for (std::size_t i = 0; i < values.size(); ++i) {
      s += (i ? ", " : "") + exact_number(values[i]);
    }
    line(key, s + "]", doc, unit);
  }
  void number_list(std::string_view key, std::vector<double>& values, std::size_t, std::size_t,
                   config::Range range, std::string_view unit, std::string_view doc) override {
    numbers(key, std::span<double>(values), range, unit, doc);
  }
  void table(std::string_view key, const config::Body& body, std::string_view doc) override {
    ExactTomlWriter child(header_.empty() ? std::string(key) : header_ + "." + std::string(key));
    body(child);
    children_ += "\n# " + std::string(doc) + "\n[" + child.header_ + "]\n" + child.text();
  }
  void table_array(std::string_view key, std::size_t&, std::size_t,
                   const std::function<void(std::size_t, Section&)>&, std::string_view) override {
    unsupported(key);
  }
  void fail(std::string_view, std::string_view) override {}

  [[nodiscard]] std::string text() const { return body_ + children_; }

 private:
  [[noreturn]] static void unsupported(std::string_view key) {
    throw std::logic_error("camera_model_to_toml: key '" + std::string(key) +
                           "' has a kind this writer does not support");
  }
  void line(std::string_view key, const std::string& value, std::string_view doc,
            std::string_view unit) {
    body_ += std::string(key) + " = " + value + "  # " + std::string(doc);
    if (!unit.empty()) body_ += " [" + std::string(unit) + "]";
    body_ += "\n";
  }

  std::string header_;
  std::string body_;
  std::string children_;
};

}  // namespace

void bind(config::Section& s, PinholeIntrinsics& k) {
  s.integer_as("width", k.width, {1, 16384}, "image width [px]");
  s.integer_as("height", k.height, {1, 16384}, "image height [px]");
  s.number("fx", k.fx, {1.0, 1e5}, "px", "focal length along x");
  s.number("fy", k.fy, {1.0, 1e5}, "px", "focal length along y");
  s.number("cx", k.cx, {-1e5, 1e5}, "px", "principal point x (pixel centres at integers)");
  s.number("cy", k.cy, {-1e5, 1e5}, "px", "principal point y (pixel centres at integers)");
  if (s.reading()) {
    // Skipped while a value is still unset (load_camera_model reports those as missing).
    if (k.width > 0 && std::isfinite(k.cx) && (k.cx < 0.0 || k.cx > k.width - 1.0)) {
      s.fail("cx", "principal point outside the image: expected a value in [0, width - 1]");
    }
    if (k.height > 0 && std::isfinite(k.cy) && (k.cy < 0.0 || k.cy > k.height - 1.0)) {
      s.fail("cy", "principal point outside the image: expected a value in [0, height - 1]");
    }
  }
}

void bind_pose(config::Section& s, Eigen::Isometry3d& T) {
  std::array<double, 9> r{};
  std::array<double, 3> t{};
  for (int i = 0; i < 3; ++i) {
    t[static_cast<std::size_t>(i)] = T.translation()(i);
    for (int j = 0; j < 3; ++j) r[static_cast<std::size_t>(3 * i + j)] = T.linear()(i, j);
  }
  s.numbers("rotation", r, {-1.0, 1.0}, "",
            "R of T_base_camera, row-major (camera axes in base coordinates are its columns)");
  s.numbers("translation_m", t, {-1e3, 1e3}, "m", "camera origin in the base frame");
  Eigen::Matrix3d R;
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) R(i, j) = r[static_cast<std::size_t>(3 * i + j)];
  }
  if (s.reading() && R.allFinite()) {
    const double orth = (R.transpose() * R - Eigen::Matrix3d::Identity()).norm();
    if (orth > kRotationTolerance || R.determinant() < 0.0) {
      s.fail("rotation", "not a rotation: |RᵀR − I| = " + std::to_string(orth) +
                             ", det = " + std::to_string(R.determinant()) +
                             " (expected orthonormal, det +1, tolerance 1e-6)");
    }
  }
  T.linear() = R;
  T.translation() = Eigen::Vector3d(t[0], t[1], t[2]);
}

void bind(config::Section& s, CameraModel& c) {
  s.number("depth_unit_m", c.depth_unit_m, {1e-6, 1.0}, "m", "metres per depth count");
  s.table("intrinsics", [&](config::Section& t) { bind(t, c.intrinsics); },
          "pinhole intrinsics of the depth-registered colour image (no distortion)");
  s.table("extrinsics", [&](config::Section& t) { bind_pose(t, c.T_base_camera); },
          "T_base_camera: p_base = R · p_camera + t (camera: x right, y down, z forward)");
}

CameraModel load_camera_model(const std::filesystem::path& file) {
  // Every field starts unset so that a key missing from the file is an error, not a default.
  CameraModel c;
  c.depth_unit_m = kUnset;
  c.intrinsics.width = -1;
  c.intrinsics.height = -1;
  c.intrinsics.fx = c.intrinsics.fy = c.intrinsics.cx = c.intrinsics.cy = kUnset;
  c.T_base_camera.matrix().topRows<3>().setConstant(kUnset);

  config::load_file(file.string(), [&](config::Section& s) {
    bind(s, c);
    std::vector<std::string> missing;
    if (std::isnan(c.depth_unit_m)) missing.emplace_back("depth_unit_m");
    const auto& k = c.intrinsics;
    if (k.width < 0) missing.emplace_back("intrinsics.width");
    if (k.height < 0) missing.emplace_back("intrinsics.height");
    if (std::isnan(k.fx)) missing.emplace_back("intrinsics.fx");
    if (std::isnan(k.fy)) missing.emplace_back("intrinsics.fy");
    if (std::isnan(k.cx)) missing.emplace_back("intrinsics.cx");
    if (std::isnan(k.cy)) missing.emplace_back("intrinsics.cy");
    if (!c.T_base_camera.linear().allFinite()) missing.emplace_back("extrinsics.rotation");
    if (!c.T_base_camera.translation().allFinite()) missing.emplace_back("extrinsics.translation_m");
    for (const auto& key : missing) s.fail(key, "no valid value: the key is missing or was rejected (a calibration gives every key)");
  });
  return c;
}

std::string camera_model_to_toml(const CameraModel& camera) {
  CameraModel copy = camera;
  ExactTomlWriter writer;
  bind(writer, copy);
  return "# imp camera calibration (host/camera/camera_model_config.hpp)\n" + writer.text();
}

}  // namespace imp::host
