// The evaluation of DESIGN.md §8 (the paper's Sec. V-C): planned and executed tool poses
// compared with the ground truth of a balloon whose true radius R(t) and centre are known.
//
// Spherical coordinates about the balloon centre, ISO convention: r = |p − c|, θ the polar
// angle from the pole (+z of the base frame), φ the azimuth from the base frame's +x axis,
// φ ∈ (−π, π]. Ground truth per sample:
//   DCS planning (geodesic distance preserved):  θ* = s / R(t) with s = |(u, v)|,
//                                               φ* = atan2(v, u) + dcs_azimuth_offset,
//                                               r* = R(t) + d
//   SCS planning (a material point tracked):     θ*, φ* of the material point's true position
//                                               (constant on a uniformly inflating sphere),
//                                               r* = R(t) + d
// The true inward normal at the ground-truth point is −(sin θ* cos φ*, sin θ* sin φ*, cos θ*);
// α is the angle between the planned tool axis (tool z, pointing into the surface) and it,
// β the same for the executed tool. φ errors are not counted where θ* < min_theta_for_phi_rad:
// near the pole a millimetre of tangential error is a large azimuth error that says nothing.
//
// Pure functions, no I/O. Units: metres and radians throughout (the tables convert).
#pragma once

#include <array>
#include <cstddef>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include <Eigen/Core>

namespace imp::eval {

/// The canonical space a path point is expressed in.
enum class Space { kScs, kDcs };

/// Who produced a tool pose: the paper's method (planning), the two baselines, the arm.
enum class Track : int { kImp = 0, kDvp = 1, kDvpo = 2, kRobot = 3 };
inline constexpr std::size_t kTrackCount = 4;
/// "IMP", "DVP", "DVPO", "Robot" (the row labels of the paper's Table I).
const char* track_name(Track track);

/// A tool pose in the robot base frame.
struct ToolPose {
  Eigen::Vector3d tip_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();  ///< tool z; need not be normalised (≠ 0)
};

/// One evaluation sample (one control tick of a run).
struct Sample {
  double t_s = 0.0;
  double radius_m = 0.0;                              ///< true R(t)
  Eigen::Vector3d centre_m = Eigen::Vector3d::Zero(); ///< balloon centre, base frame
  Eigen::Vector2d uv_m = Eigen::Vector2d::Zero();     ///< path point in canonical space
  Space space = Space::kDcs;
  double offset_m = 0.0;  ///< normal offset d (positive: above the surface)
  /// SCS samples: the true position of the material point the path point sits on.
  std::optional<Eigen::Vector3d> material_point_m;
  /// Poses indexed by Track; absent where that track did not produce one.
  std::array<std::optional<ToolPose>, kTrackCount> poses;
};

struct Spherical {
  double r = 0.0;
  double theta = 0.0;  ///< polar angle from +z [rad], [0, π]
  double phi = 0.0;    ///< azimuth from +x [rad], (−π, π]
};
[[nodiscard]] Spherical to_spherical(const Eigen::Vector3d& p_m, const Eigen::Vector3d& centre_m);
/// Wraps an angle difference to (−π, π].
[[nodiscard]] double wrap_angle(double a);

struct MetricsOptions {
  /// φ errors are skipped where θ* is below this [rad] (0.1 rad ≈ 1 cm from the pole at
  /// R = 10 cm; the paper's circle sits at θ* ≈ 0.23–0.25).
  double min_theta_for_phi_rad = 0.1;
  /// Azimuth of the DCS u axis measured from the base frame's +x axis [rad].
  double dcs_azimuth_offset_rad = 0.0;
};

struct GroundTruth {
  Spherical target;                ///< r*, θ*, φ*
  Eigen::Vector3d centre_m;        ///< balloon centre
  Eigen::Vector3d point_m;         ///< the ground-truth tool-tip position
  Eigen::Vector3d inward_normal;   ///< unit, at the ground-truth point
  bool phi_counted = false;        ///< θ* ≥ min_theta_for_phi_rad
};

/// Why a sample was not evaluated (counted, never thrown).
enum class Rejection { kNone, kNonFinite, kBadRadius, kMissingMaterialPoint };

/// Ground truth of one sample, or the reason it has none.
[[nodiscard]] Rejection ground_truth(const Sample& s, const MetricsOptions& options,
                                     GroundTruth& out);

/// Signed errors of one pose against the ground truth (measured − true).
struct PoseErrors {
  double r_m = 0.0;
  double theta_rad = 0.0;
  double phi_rad = 0.0;  ///< meaningful only when phi_counted
  bool phi_counted = false;
  double angle_rad = 0.0;  ///< α (planning tracks) or β (Robot): unsigned, [0, π]
};
/// Returns std::nullopt for a non-finite pose or a zero axis.
[[nodiscard]] std::optional<PoseErrors> pose_errors(const ToolPose& pose, const GroundTruth& truth);

/// RMSE and mean ± std (population std, so rmse² = mean² + std²) of a series of errors.
struct ErrorStats {
  std::size_t count = 0;
  double rmse = 0.0;
  double mean = 0.0;
  double std = 0.0;
  double max_abs = 0.0;  ///< largest |error|
};

/// Accumulates errors one at a time (no storage).
class StatsAccumulator {
 public:
  void add(double e);
  [[nodiscard]] ErrorStats stats() const;

 private:
  std::size_t n_ = 0;
  double mean_ = 0.0;
  double m2_ = 0.0;  // Welford
  double max_abs_ = 0.0;
};

/// The four quantities of a track: r [m], θ, φ, α or β [rad].
struct TrackMetrics {
  ErrorStats r_m;
  ErrorStats theta_rad;
  ErrorStats phi_rad;
  ErrorStats angle_rad;
  std::size_t invalid_poses = 0;  ///< non-finite poses or zero axes
  [[nodiscard]] bool empty() const { return r_m.count == 0; }
};

struct RunMetrics {
  std::array<TrackMetrics, kTrackCount> tracks;
  std::size_t samples = 0;                 ///< samples given
  std::size_t rejected_non_finite = 0;
  std::size_t rejected_bad_radius = 0;
  std::size_t rejected_missing_material_point = 0;
  std::size_t phi_skipped_near_pole = 0;   ///< samples whose φ was not counted
  [[nodiscard]] const TrackMetrics& track(Track t) const {
    return tracks[static_cast<std::size_t>(t)];
  }
  [[nodiscard]] std::size_t rejected() const {
    return rejected_non_finite + rejected_bad_radius + rejected_missing_material_point;
  }
};

/// Evaluates a whole run (Table I / Table III quantities for every track present).
[[nodiscard]] RunMetrics evaluate_run(std::span<const Sample> samples,
                                      const MetricsOptions& options = {});

/// Per-sample error record, for CSV logs and plots.
struct SampleErrors {
  double t_s = 0.0;
  Rejection rejection = Rejection::kNone;
  GroundTruth truth;
  std::array<std::optional<PoseErrors>, kTrackCount> errors;
};
[[nodiscard]] std::vector<SampleErrors> per_sample_errors(std::span<const Sample> samples,
                                                          const MetricsOptions& options = {});

/// Table II (physical point tracking through ζ): per base-frame axis, the error of the tool tip
/// against the material point plus the planned offset along the true outward normal there,
/// e = tip − (m + d · n_out(m)). This equals the paper's "probe difference minus its initial
/// value" for a point near the pole, and stays exact away from it. SCS samples with a material
/// point only; others are skipped.
struct PointTrackingMetrics {
  std::array<ErrorStats, 3> axis_m;  ///< x, y, z
  std::size_t samples = 0;
};
[[nodiscard]] PointTrackingMetrics evaluate_point_tracking(std::span<const Sample> samples,
                                                           Track track);

/// Fig. 12: contact force while the offset is ramped down.
struct ForceSample {
  double t_s = 0.0;
  double offset_m = 0.0;  ///< commanded normal offset d (negative: pressing)
  double force_n = 0.0;   ///< contact force along the normal (≥ 0)
  bool in_contact = false;
};

/// A least-squares line force = slope · (−offset) + intercept over the in-contact samples.
struct ForceLine {
  double slope_n_per_m = 0.0;
  double intercept_n = 0.0;
  std::size_t count = 0;
};
[[nodiscard]] ForceLine fit_force_line(std::span<const ForceSample> samples);

struct ForceBandResult {
  std::size_t samples_checked = 0;  ///< deforming in-contact samples compared with the band
  std::size_t outside_band = 0;     ///< of them, outside [low − tol, high + tol]
  double max_excess_n = 0.0;        ///< largest distance outside the band
  /// Contact broken, once made, while the planned offset was below zero (pressing).
  bool contact_lost_after_made = false;
  /// Contact broken again at a planned offset ≥ 0: the tool grazing the moving surface as the
  /// ramp crosses it, meant to be above it. Reported, not a failure.
  std::size_t approach_breaks = 0;
  double first_contact_t_s = -1.0;  ///< −1: never in contact
  double max_force_n = 0.0;
  bool above_limit = false;
  ForceLine still_a, still_b;
  [[nodiscard]] bool passed() const {
    return first_contact_t_s >= 0.0 && outside_band == 0 && !contact_lost_after_made &&
           !above_limit;
  }
};
/// Compares a deforming run with the band spanned by the lines fitted to two still runs
/// (R_min and R_max) at the same commanded offset; only offsets within the still runs' range
/// are compared. `tolerance_n` widens the band on both sides.
[[nodiscard]] ForceBandResult check_force_band(std::span<const ForceSample> still_a,
                                               std::span<const ForceSample> still_b,
                                               std::span<const ForceSample> deforming,
                                               double force_limit_n, double tolerance_n);

}  // namespace imp::eval
