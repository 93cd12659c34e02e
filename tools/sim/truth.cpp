#include "tools/sim/truth.hpp"

#include <algorithm>
#include <charconv>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string_view>

#include "tools/sim/ground_truth.hpp"

namespace imp::sim {
namespace {

constexpr std::size_t kToolColumns = 17;  // tool pose (7), velocity (3), contact (7)

std::vector<std::string_view> split(std::string_view line) {
  std::vector<std::string_view> out;
  std::size_t start = 0;
  for (;;) {
    const std::size_t comma = line.find(',', start);
    out.push_back(line.substr(start, comma - start));
    if (comma == std::string_view::npos) break;
    start = comma + 1;
  }
  return out;
}

class CsvFile {
 public:
  explicit CsvFile(std::string path) : path_(std::move(path)), in_(path_) {
    if (!in_) throw std::runtime_error("cannot open '" + path_ + "'");
  }
  bool next(std::string& line) {
    if (!std::getline(in_, line)) return false;
    ++line_no_;
    return true;
  }
  [[noreturn]] void fail(const std::string& what) const {
    throw std::runtime_error(path_ + ":" + std::to_string(line_no_) + ": " + what);
  }
  template <class T>
  T number(std::string_view field) const {
    T v{};
    const auto r = std::from_chars(field.data(), field.data() + field.size(), v);
    if (r.ec != std::errc() || r.ptr != field.data() + field.size()) {
      fail("'" + std::string(field) + "' is not a number");
    }
    return v;
  }

 private:
  std::string path_;
  std::ifstream in_;
  std::size_t line_no_ = 0;
};

std::string in_dir(const std::string& dir, const char* name) {
  return (std::filesystem::path(dir) / name).string();
}

host::CameraModel read_camera(const std::string& path) {
  CsvFile f(path);
  std::string line;
  if (!f.next(line) || !f.next(line)) f.fail("expected a header and one row");
  const auto c = split(line);
  if (c.size() != 19) f.fail("expected 19 columns, found " + std::to_string(c.size()));
  host::CameraModel m;
  m.intrinsics.width = f.number<int>(c[0]);
  m.intrinsics.height = f.number<int>(c[1]);
  m.intrinsics.fx = f.number<double>(c[2]);
  m.intrinsics.fy = f.number<double>(c[3]);
  m.intrinsics.cx = f.number<double>(c[4]);
  m.intrinsics.cy = f.number<double>(c[5]);
  m.depth_unit_m = f.number<double>(c[6]);
  Eigen::Matrix4d T = Eigen::Matrix4d::Identity();
  for (int r = 0; r < 3; ++r) {
    for (int k = 0; k < 4; ++k) T(r, k) = f.number<double>(c[static_cast<std::size_t>(7 + 4 * r + k)]);
  }
  m.T_base_camera = Eigen::Isometry3d(T);
  return m;
}

std::uint32_t get_u32(std::ifstream& in) {
  unsigned char b[4];
  in.read(reinterpret_cast<char*>(b), 4);
  return static_cast<std::uint32_t>(b[0]) | static_cast<std::uint32_t>(b[1]) << 8 |
         static_cast<std::uint32_t>(b[2]) << 16 | static_cast<std::uint32_t>(b[3]) << 24;
}
std::uint64_t get_u64(std::ifstream& in) {
  const std::uint64_t lo = get_u32(in);
  const std::uint64_t hi = get_u32(in);
  return lo | hi << 32;
}

}  // namespace

GroundTruthReader::GroundTruthReader(const std::string& dir)
    : dir_(dir),
      scenario_(load_scenario(in_dir(dir, "scenario.toml"))),
      balloon_(scenario_.object),
      camera_(read_camera(in_dir(dir, "camera.csv"))) {
  timestep_ns_ = std::llround(scenario_.physics.timestep_s * 1e9);
  std::string line;
  {
    CsvFile f(in_dir(dir, "physics.csv"));
    if (!f.next(line)) f.fail("no header");
    const auto head = split(line);
    if (head.size() < 2 + 3 + kToolColumns || (head.size() - 2 - kToolColumns) % 3 != 0 ||
        head[0] != "t_ns" || head[1] != "radius_m") {
      f.fail("not a physics.csv header");
    }
    const std::size_t n = (head.size() - 2 - kToolColumns) / 3;
    if (n > kMaxJoints) f.fail("more joints than the simulator supports");
    for (std::size_t j = 0; j < n; ++j) {
      const std::string_view h = head[2 + j];
      if (h.substr(0, 2) != "q_") f.fail("column " + std::to_string(3 + j) + " is not q_<joint>");
      joint_names_.emplace_back(h.substr(2));
    }
    while (f.next(line)) {
      const auto c = split(line);
      if (c.size() != head.size()) {
        f.fail("expected " + std::to_string(head.size()) + " columns, found " +
               std::to_string(c.size()));
      }
      StepRecord r;
      r.t_ns = f.number<std::int64_t>(c[0]);
      r.radius_m = f.number<double>(c[1]);
      r.joint_count = n;
      for (std::size_t j = 0; j < n; ++j) {
        r.q_rad[j] = f.number<double>(c[2 + j]);
        r.qd_rad_s[j] = f.number<double>(c[2 + n + j]);
        r.tau_nm[j] = f.number<double>(c[2 + 2 * n + j]);
      }
      std::size_t k = 2 + 3 * n;
      auto next = [&] { return f.number<double>(c[k++]); };
      const double px = next(), py = next(), pz = next();
      const double qw = next(), qx = next(), qy = next(), qz = next();
      r.T_base_tool = Eigen::Isometry3d::Identity();
      r.T_base_tool.translation() = Eigen::Vector3d(px, py, pz);
      r.T_base_tool.linear() = Eigen::Quaterniond(qw, qx, qy, qz).normalized().toRotationMatrix();
      const double vx = next(), vy = next(), vz = next();
      r.v_tool_base_m_s = Eigen::Vector3d(vx, vy, vz);
      const std::string_view contact = c[k++];
      if (contact != "0" && contact != "1") f.fail("in_contact must be 0 or 1");
      r.contact.in_contact = contact == "1";
      r.contact.penetration_m = next();
      r.contact.penetration_rate_m_s = next();
      r.contact.force_n = next();
      const double fx = next(), fy = next(), fz = next();
      r.contact.force_base_n = Eigen::Vector3d(fx, fy, fz);
      if (r.contact.force_n > 0.0) r.contact.normal_base = r.contact.force_base_n / r.contact.force_n;
      if (!steps_.empty() && r.t_ns <= steps_.back().t_ns) f.fail("time does not increase");
      steps_.push_back(r);
    }
  }
  {
    CsvFile f(in_dir(dir, "frames.csv"));
    if (!f.next(line) || line.rfind("sequence,capture_time_ns,", 0) != 0) {
      f.fail("not a frames.csv header");
    }
    while (f.next(line)) {
      const auto c = split(line);
      if (c.size() != 7) f.fail("expected 7 columns, found " + std::to_string(c.size()));
      LoggedFrame fr;
      fr.sequence = f.number<std::uint64_t>(c[0]);
      fr.capture_time_ns = f.number<std::int64_t>(c[1]);
      fr.radius_m = f.number<double>(c[2]);
      fr.object_pixels = f.number<std::uint64_t>(c[3]);
      fr.robot_pixels = f.number<std::uint64_t>(c[4]);
      fr.valid_depth_pixels = f.number<std::uint64_t>(c[5]);
      fr.patch_visible_fraction = f.number<double>(c[6]);
      frames_.push_back(fr);
    }
  }
}

const StepRecord& GroundTruthReader::step_at(std::int64_t t_ns) const {
  if (steps_.empty() || t_ns < steps_.front().t_ns || t_ns >= steps_.back().t_ns + timestep_ns_) {
    throw std::out_of_range("ground truth: t = " + std::to_string(t_ns) +
                            " ns is outside the logged steps of '" + dir_ + "'");
  }
  const auto it = std::upper_bound(steps_.begin(), steps_.end(), t_ns,
                                   [](std::int64_t t, const StepRecord& r) { return t < r.t_ns; });
  return *std::prev(it);
}

double GroundTruthReader::radius_m(std::int64_t t_ns) const {
  return balloon_.radius_m(1e-9 * static_cast<double>(t_ns));
}

SurfacePoint GroundTruthReader::surface_point(const Eigen::Vector3d& direction_base,
                                              std::int64_t t_ns) const {
  const double t_s = 1e-9 * static_cast<double>(t_ns);
  const StepRecord& r = step_at(t_ns);
  return balloon_.surface_point(direction_base, t_s, balloon_.dent(r.contact, radius_m(t_ns)));
}

void GroundTruthReader::for_each_mask(
    const std::function<void(std::uint64_t, std::int64_t, std::span<const std::uint8_t>)>& visit)
    const {
  const std::string path = in_dir(dir_, "masks.bin");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error("cannot open '" + path + "'");
  char magic[sizeof(kMaskFileMagic)];
  in.read(magic, sizeof(magic));
  if (!in || !std::equal(magic, magic + sizeof(magic), kMaskFileMagic)) {
    throw std::runtime_error("'" + path + "' is not a mask file (magic IMPMASK1)");
  }
  const std::size_t w = get_u32(in);
  const std::size_t h = get_u32(in);
  if (!in || w == 0 || h == 0 || w > 65536 || h > 65536) {
    throw std::runtime_error("'" + path + "': bad image size");
  }
  std::vector<std::uint32_t> runs;
  std::vector<std::uint8_t> labels;
  for (std::size_t frame = 0;; ++frame) {
    const std::uint64_t seq = get_u64(in);
    if (in.eof()) break;
    const auto t = static_cast<std::int64_t>(get_u64(in));
    const std::size_t count = get_u32(in);
    if (!in || count > w * h) {
      throw std::runtime_error("'" + path + "': frame " + std::to_string(frame) +
                               " is truncated or holds too many runs");
    }
    runs.resize(count);
    for (auto& r : runs) r = get_u32(in);
    if (!in) throw std::runtime_error("'" + path + "': frame " + std::to_string(frame) + " is truncated");
    decode_label_runs(runs, w * h, labels);
    visit(seq, t, labels);
  }
}

}  // namespace imp::sim
