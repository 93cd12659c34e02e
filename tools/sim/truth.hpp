// Reading a ground-truth log back (layout: docs/ground-truth.md) and asking it for the exact
// truth at a time t: the step record in force (joint state, tool pose, contact force), R(t), the
// balloon centre and the true surface point and normal along a direction, with the dent the
// tool made then. What the evaluation and the dry run call after (or beside) a simulated run.
//
// In-process, during a run, the same answers come from the live objects:
//   World::last_step()       the StepRecord of the last physics step (R, q, q̇, τ, tool, contact)
//   World::contact_now()     the contact at the current state (the force sensor's reading)
//   World::balloon()         Balloon::radius_m(t), center_base_m(), surface_point(ω, t, dent),
//                            ray_hit(o, d, t), dent(contact, R)
//
// Not for the real-time path: reading allocates and throws std::runtime_error naming the file
// and line of the first problem.
#pragma once

#include <cstdint>
#include <functional>
#include <span>
#include <string>
#include <vector>

#include "host/camera/rgbd_frame.hpp"
#include "tools/sim/balloon.hpp"
#include "tools/sim/scenario.hpp"
#include "tools/sim/world.hpp"

namespace imp::sim {

/// One row of frames.csv.
struct LoggedFrame {
  std::uint64_t sequence = 0;
  std::int64_t capture_time_ns = 0;
  double radius_m = 0.0;
  std::uint64_t object_pixels = 0;
  std::uint64_t robot_pixels = 0;
  std::uint64_t valid_depth_pixels = 0;
  double patch_visible_fraction = 0.0;
};

class GroundTruthReader {
 public:
  /// Reads scenario.toml, camera.csv, physics.csv and frames.csv of a log directory (masks.bin
  /// is streamed by for_each_mask()). Every number reads back to the double that was logged.
  explicit GroundTruthReader(const std::string& dir);

  [[nodiscard]] const Scenario& scenario() const { return scenario_; }
  [[nodiscard]] const Balloon& balloon() const { return balloon_; }
  [[nodiscard]] const host::CameraModel& camera() const { return camera_; }
  [[nodiscard]] const std::vector<std::string>& joint_names() const { return joint_names_; }
  [[nodiscard]] const std::vector<StepRecord>& steps() const { return steps_; }
  [[nodiscard]] const std::vector<LoggedFrame>& frames() const { return frames_; }

  /// The physics step in force at t: the last one that started at or before t_ns.
  /// Throws std::out_of_range before the first step or after the end of the last.
  [[nodiscard]] const StepRecord& step_at(std::int64_t t_ns) const;
  /// R(t) from the scenario's law (exact at any t, not only at logged instants).
  [[nodiscard]] double radius_m(std::int64_t t_ns) const;
  /// The true surface point and normal along ω from the centre at t, with the dent of the
  /// contact in force then (Balloon::surface_point()).
  [[nodiscard]] SurfacePoint surface_point(const Eigen::Vector3d& direction_base,
                                           std::int64_t t_ns) const;

  /// Calls `visit` with each frame's label image (PixelLabel per pixel, row-major) from
  /// masks.bin, in order. Throws std::runtime_error on a damaged file.
  void for_each_mask(const std::function<void(std::uint64_t sequence, std::int64_t capture_time_ns,
                                              std::span<const std::uint8_t> labels)>& visit) const;

 private:
  std::string dir_;
  Scenario scenario_;
  Balloon balloon_;
  host::CameraModel camera_;
  std::vector<std::string> joint_names_;
  std::vector<StepRecord> steps_;
  std::vector<LoggedFrame> frames_;
  std::int64_t timestep_ns_ = 1'000'000;
};

}  // namespace imp::sim
