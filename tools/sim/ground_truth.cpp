#include "tools/sim/ground_truth.hpp"

#include <charconv>
#include <cstdio>
#include <filesystem>
#include <stdexcept>
#include <system_error>

namespace imp::sim {
namespace {

void append(std::string& s, double v) {
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof(buf), v);  // shortest round-trip form
  s.append(buf, r.ptr);
}
void append(std::string& s, std::int64_t v) {
  char buf[24];
  const auto r = std::to_chars(buf, buf + sizeof(buf), v);
  s.append(buf, r.ptr);
}
void append(std::string& s, std::uint64_t v) {
  char buf[24];
  const auto r = std::to_chars(buf, buf + sizeof(buf), v);
  s.append(buf, r.ptr);
}

template <class T>
void put_le(std::ofstream& out, T v) {
  unsigned char b[sizeof(T)];
  auto u = static_cast<std::uint64_t>(v);
  for (std::size_t i = 0; i < sizeof(T); ++i) b[i] = static_cast<unsigned char>((u >> (8 * i)) & 0xFF);
  out.write(reinterpret_cast<const char*>(b), sizeof(T));
}

std::ofstream open_file(const std::string& path, std::ios::openmode mode) {
  std::ofstream out(path, mode | std::ios::trunc);
  if (!out) throw std::runtime_error("cannot open '" + path + "' for writing");
  return out;
}

std::string frame_name(const std::string& dir, const char* stem, std::uint64_t seq,
                       const char* ext) {
  char buf[64];
  std::snprintf(buf, sizeof(buf), "%s_%06llu.%s", stem, static_cast<unsigned long long>(seq), ext);
  return (std::filesystem::path(dir) / buf).string();
}

}  // namespace

void encode_label_runs(std::span<const std::uint8_t> labels, std::vector<std::uint32_t>& runs) {
  runs.clear();
  constexpr std::uint32_t kMaxRun = (1u << 30) - 1;
  std::size_t i = 0;
  while (i < labels.size()) {
    const std::uint8_t l = labels[i];
    std::size_t j = i + 1;
    while (j < labels.size() && labels[j] == l && j - i < kMaxRun) ++j;
    runs.push_back((static_cast<std::uint32_t>(l & 3u) << 30) | static_cast<std::uint32_t>(j - i));
    i = j;
  }
}

void decode_label_runs(std::span<const std::uint32_t> runs, std::size_t pixel_count,
                       std::vector<std::uint8_t>& labels) {
  labels.clear();
  labels.reserve(pixel_count);
  for (std::uint32_t r : runs) {
    const std::size_t len = r & ((1u << 30) - 1);
    if (len == 0 || labels.size() + len > pixel_count) {
      throw std::runtime_error("mask runs exceed the image or hold an empty run");
    }
    labels.insert(labels.end(), len, static_cast<std::uint8_t>(r >> 30));
  }
  if (labels.size() != pixel_count) {
    throw std::runtime_error("mask runs cover " + std::to_string(labels.size()) + " pixels, not " +
                             std::to_string(pixel_count));
  }
}

void write_pgm16(const std::string& path, int width, int height,
                 std::span<const std::uint16_t> values) {
  std::ofstream out = open_file(path, std::ios::binary);
  out << "P5\n" << width << " " << height << "\n65535\n";
  for (std::uint16_t v : values) {
    const char b[2] = {static_cast<char>(v >> 8), static_cast<char>(v & 0xFF)};
    out.write(b, 2);
  }
  if (!out) throw std::runtime_error("cannot write '" + path + "'");
}

void write_ppm_from_bgr(const std::string& path, int width, int height,
                        std::span<const std::uint8_t> bgr) {
  std::ofstream out = open_file(path, std::ios::binary);
  out << "P6\n" << width << " " << height << "\n255\n";
  for (std::size_t i = 0; i + 2 < bgr.size(); i += 3) {
    const char px[3] = {static_cast<char>(bgr[i + 2]), static_cast<char>(bgr[i + 1]),
                        static_cast<char>(bgr[i])};
    out.write(px, 3);
  }
  if (!out) throw std::runtime_error("cannot write '" + path + "'");
}

GroundTruthLog::GroundTruthLog(const std::string& dir, const Scenario& scenario,
                               const World& world, const host::CameraModel& camera,
                               std::int64_t frame_images_every)
    : dir_(dir), images_every_(frame_images_every) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) throw std::runtime_error("cannot create the log directory '" + dir + "': " + ec.message());
  const std::filesystem::path root(dir);

  {
    std::ofstream sc = open_file((root / "scenario.toml").string(), std::ios::out);
    sc << "# The scenario of this run, every key (imp sim ground-truth log).\n" << to_toml(scenario);
  }
  {
    std::ofstream cam = open_file((root / "camera.csv").string(), std::ios::out);
    std::string s =
        "width,height,fx,fy,cx,cy,depth_unit_m,"
        "T00,T01,T02,T03,T10,T11,T12,T13,T20,T21,T22,T23\n";
    append(s, static_cast<std::int64_t>(camera.intrinsics.width));
    s += ',';
    append(s, static_cast<std::int64_t>(camera.intrinsics.height));
    for (double v : {camera.intrinsics.fx, camera.intrinsics.fy, camera.intrinsics.cx,
                     camera.intrinsics.cy, camera.depth_unit_m}) {
      s += ',';
      append(s, v);
    }
    const Eigen::Matrix4d T = camera.T_base_camera.matrix();
    for (int r = 0; r < 3; ++r) {
      for (int c = 0; c < 4; ++c) {
        s += ',';
        append(s, T(r, c));
      }
    }
    cam << s << "\n";
  }

  physics_ = open_file((root / "physics.csv").string(), std::ios::out);
  std::string h = "t_ns,radius_m";
  for (const char* prefix : {"q_", "qd_", "tau_"}) {
    for (const auto& name : world.joint_names()) h += "," + std::string(prefix) + name;
  }
  h += ",tool_x_m,tool_y_m,tool_z_m,tool_qw,tool_qx,tool_qy,tool_qz,tool_vx_m_s,tool_vy_m_s,"
       "tool_vz_m_s,in_contact,penetration_m,penetration_rate_m_s,force_n,force_x_n,force_y_n,"
       "force_z_n\n";
  physics_ << h;

  frames_ = open_file((root / "frames.csv").string(), std::ios::out);
  frames_ << "sequence,capture_time_ns,radius_m,object_pixels,robot_pixels,valid_depth_pixels,"
             "patch_visible_fraction\n";

  masks_ = open_file((root / "masks.bin").string(), std::ios::binary);
  masks_.write(kMaskFileMagic, sizeof(kMaskFileMagic));
  put_le<std::uint32_t>(masks_, static_cast<std::uint32_t>(camera.intrinsics.width));
  put_le<std::uint32_t>(masks_, static_cast<std::uint32_t>(camera.intrinsics.height));
}

GroundTruthLog::~GroundTruthLog() = default;

void GroundTruthLog::log_step(const StepRecord& r) {
  std::string& s = step_line_;
  s.clear();
  append(s, r.t_ns);
  s += ',';
  append(s, r.radius_m);
  for (const auto* a : {&r.q_rad, &r.qd_rad_s, &r.tau_nm}) {
    for (std::size_t j = 0; j < r.joint_count; ++j) {
      s += ',';
      append(s, (*a)[j]);
    }
  }
  const Eigen::Vector3d p = r.T_base_tool.translation();
  const Eigen::Quaterniond q(r.T_base_tool.linear());
  for (double v : {p.x(), p.y(), p.z(), q.w(), q.x(), q.y(), q.z(), r.v_tool_base_m_s.x(),
                   r.v_tool_base_m_s.y(), r.v_tool_base_m_s.z()}) {
    s += ',';
    append(s, v);
  }
  s += r.contact.in_contact ? ",1" : ",0";
  for (double v : {r.contact.penetration_m, r.contact.penetration_rate_m_s, r.contact.force_n,
                   r.contact.force_base_n.x(), r.contact.force_base_n.y(),
                   r.contact.force_base_n.z()}) {
    s += ',';
    append(s, v);
  }
  s += '\n';
  physics_.write(s.data(), static_cast<std::streamsize>(s.size()));
}

void GroundTruthLog::log_frame(const host::RgbdFrame& frame, const FrameGroundTruth& t) {
  std::string& s = frame_line_;
  s.clear();
  append(s, t.sequence);
  s += ',';
  append(s, t.capture_time_ns);
  s += ',';
  append(s, t.radius_m);
  for (std::size_t v : {t.object_pixels, t.robot_pixels, t.valid_depth_pixels}) {
    s += ',';
    append(s, static_cast<std::uint64_t>(v));
  }
  s += ',';
  append(s, t.patch_visible_fraction);
  s += '\n';
  frames_.write(s.data(), static_cast<std::streamsize>(s.size()));

  encode_label_runs(t.label, runs_);
  put_le<std::uint64_t>(masks_, t.sequence);
  put_le<std::int64_t>(masks_, t.capture_time_ns);
  put_le<std::uint32_t>(masks_, static_cast<std::uint32_t>(runs_.size()));
  for (std::uint32_t r : runs_) put_le<std::uint32_t>(masks_, r);

  if (images_every_ > 0 && t.sequence % static_cast<std::uint64_t>(images_every_) == 0) {
    write_pgm16(frame_name(dir_, "depth", t.sequence, "pgm"), frame.width(), frame.height(),
                frame.depth);
    write_ppm_from_bgr(frame_name(dir_, "color", t.sequence, "ppm"), frame.width(),
                       frame.height(), frame.bgr);
  }
}

void GroundTruthLog::flush() {
  physics_.flush();
  frames_.flush();
  masks_.flush();
  if (!physics_ || !frames_ || !masks_) {
    throw std::runtime_error("writing the ground-truth log in '" + dir_ + "' failed");
  }
}

}  // namespace imp::sim
