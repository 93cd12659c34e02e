// The FEM deformation tracker (paper Sec. IV-A, the method of Petit et al., refs [24], [25]):
// a tetrahedral mesh of the object, co-rotational linear elasticity, implicit Euler integration
// solved by warm-started conjugate gradients, driven by the segmented point cloud.
//
// One call of track() per camera frame:
//   1. rigid pre-registration (first frame, after reset() or after the track was lost): ICP of
//      the rest-shape mesh's visible surface vertices onto the cloud, starting from the current
//      rigid pose; the mesh is reset to its rest shape at the registered pose;
//   2. prediction from the previous motion: x̃ = x + h·v;
//   3. visibility: the surface triangles are rendered into a z-buffer at reduced resolution from
//      the camera; a surface vertex is visible when it is in front in that z-buffer, the cloud
//      covers its pixel, and (when the observed depth image is given) nothing observed is nearer
//      to the camera than the vertex by more than `occlusion_tolerance_m`;
//   4. data-driven update, `iterations` times: correspondences both ways between the cloud and
//      the visible surface vertices (vertex → nearby points as a point-to-plane target; point →
//      nearest visible vertex; optionally read against the rest shape's curvature), gated
//      against outliers (a robust scale of the residuals) and weighted by the cloud's
//      per-point weights (which fall off near the mask contour); one
//      Newton step of the implicit Euler equations
//        (M + h·C + h²·(K + K_d)) Δx = M (x̃ − x) + h² (f_elastic + f_data) − h·C (x − x_n),
//      C = α M + β K, solved by PCG warm-started from the current estimate (the prediction on
//      the first update). With adapt_rest_scale the rest shape grows uniformly to fit the
//      visible data before each solve (active deformation: breathing, inflating). Occluded
//      vertices get no data term and follow the elastic and inertial forces; the base nodes
//      (TetMesh::fixed) never move.
//
// Positions are in the robot base frame [m]. The tracker owns its buffers: construction
// allocates and may throw; track() never throws, and after the buffers have grown to the largest
// cloud seen it does not allocate. Bad input (an empty cloud, non-finite points, a bad camera
// model, weights of the wrong size) gives a counted rejection or a frame status, never a crash.
#pragma once

#include <cstdint>
#include <memory>
#include <span>
#include <string_view>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "host/camera/rgbd_frame.hpp"
#include "host/mesh/surface_extraction.hpp"
#include "host/mesh/tet_mesh.hpp"
#include "host/pointcloud/point_cloud.hpp"
#include "shared/config/config.hpp"

namespace imp::host {

/// Parameters of the tracker (TOML table [tracker]; docs/tracking.md lists every key).
struct FemTrackerConfig {
  // Material and integration.
  double young_modulus_pa = 3000.0;    ///< E [Pa]
  double poisson_ratio = 0.3;          ///< ν, in (−0.99, 0.49)
  double density_kg_m3 = 1000.0;       ///< ρ [kg/m³] (lumped mass)
  double mass_damping_1ps = 2.0;       ///< Rayleigh α [1/s]
  double stiffness_damping_s = 0.005;  ///< Rayleigh β [s]
  double time_step_s = 1.0 / 30.0;     ///< h when frame times are not used or not plausible
  /// Use the difference of capture times as h when it lies in [h/4, 4h].
  bool use_capture_times = true;
  // Data term.
  double data_stiffness_n_pm = 2000.0;  ///< spring constant of a fully weighted vertex [N/m]
  /// Relative weight of the point → vertex direction (against vertex → points, weight 1).
  double cloud_to_mesh_weight = 0.25;
  /// Radius of the neighbourhood whose points make a vertex's point-to-plane target [m].
  double vertex_neighbourhood_m = 0.004;
  /// Measure the points' normal offsets from the curved surface through the vertex instead of
  /// from its tangent plane: a point at tangential distance t counts with offset dn + κt²/2, κ
  /// the rest shape's least-squares normal curvature over the vertex's 1-ring divided by the
  /// rest scale. The plane reading sinks every vertex of a convex surface by the mean sag of its
  /// points (t²/2R). On in the dry run's pipeline (tools/dryrun/pipeline.toml), where it
  /// removes that bias (visible vertices −0.080 → −0.013 mm, planning r 8–16 % lower); off by
  /// default because with the default 2-ring patch normals it made the azimuth errors up to
  /// 18 % worse (docs/tracking.md).
  bool curvature_correction = false;
  /// A vertex gets a data term only with this many points around it (stray points and
  /// outliers alone do not make a vertex visible).
  int min_support_points = 3;
  /// Correspondences farther than this are never used [m].
  double max_correspondence_m = 0.02;
  /// Gate: residuals above max(min_gate, gate_sigmas · robust scale) are rejected as outliers.
  double gate_sigmas = 3.0;
  double min_gate_m = 0.003;  ///< [m]
  /// Active-deformation prior: every update fits a uniform growth s of the rest shape about the
  /// mesh-frame origin to the visible data (rest shape s·X), so that occluded parts of a
  /// breathing/inflating object follow the growth instead of resisting it. s ∈ [1/max, max].
  bool adapt_rest_scale = true;
  double max_rest_scale = 1.5;
  // Solver.
  int iterations = 2;          ///< correspondence + Newton updates per frame
  int cg_max_iterations = 40;  ///< per update
  double cg_tolerance = 1e-4;  ///< relative residual
  /// Threads sharing the element loops and the matrix products (rt::WorkSharing): 1 the
  /// tracking thread alone; more add helpers that join when they get a core. The results are
  /// bit-identical for any value.
  int threads = 2;
  // Visibility.
  int render_downsample = 4;                  ///< z-buffer resolution = camera resolution / this
  double self_occlusion_tolerance_m = 0.004;  ///< vertex vs its own z-buffer [m]
  double occlusion_tolerance_m = 0.01;        ///< observed depth nearer than the vertex by this [m]
  /// Vertices whose normal makes a cosine below this with the view ray get no data term.
  double min_view_cosine = 0.1;
  // Rigid pre-registration and loss.
  int rigid_iterations = 20;
  /// Also fit the rotation in the pre-registration. Off by default: a dome's visible part is
  /// invariant to rotations about its centre, so only the translation is observable.
  bool register_rotation = false;
  double lost_residual_m = 0.01;       ///< residual RMS above this …
  double min_visible_fraction = 0.05;  ///< … or visible fraction below this …
  int lost_after_frames = 5;           ///< … for this many frames in a row: lost, re-register
};

void bind(config::Section& s, FemTrackerConfig& c);

/// What happened to one frame.
enum class TrackStatus : std::uint8_t {
  kTracked = 0,  ///< data-driven update done
  kRegistered,   ///< rigid pre-registration, then the update
  kNoData,       ///< empty cloud or nothing visible: prediction and elastic forces only
  kBadInput,     ///< unusable camera model or cloud arrays: the state was not advanced
  kLost,         ///< tracking lost this frame; the next frame re-registers
};
[[nodiscard]] std::string_view to_string(TrackStatus s);

/// The tracker's output for one frame. Per-vertex arrays follow surface().vertex_nodes.
struct TrackedFrame {
  std::int64_t capture_time_ns = 0;
  TrackStatus status = TrackStatus::kNoData;
  std::vector<Eigen::Vector3d> positions_m;  ///< surface vertex positions, robot base frame
  std::vector<Eigen::Vector3d> normals;      ///< unit outward vertex normals
  std::vector<std::uint8_t> visible;         ///< 1 = the vertex had a data term this frame
  std::size_t visible_count = 0;
  double visible_fraction = 0.0;    ///< visible_count / number of surface vertices not fixed
  double residual_rms_m = 0.0;      ///< RMS of the accepted vertex → cloud distances after update
  double rest_scale = 1.0;          ///< growth of the rest shape (1 without adapt_rest_scale)
  int iterations = 0;               ///< data-driven updates done
  int cg_iterations = 0;            ///< CG iterations summed over the updates
  double time_s = 0.0;              ///< wall time of track()
  std::size_t points_used = 0;      ///< finite points with positive weight
  std::size_t points_invalid = 0;   ///< non-finite or negative-weight points skipped
  std::size_t correspondences = 0;  ///< accepted, both directions, last update
  std::size_t outliers_rejected = 0;  ///< gated out, both directions, last update
};

class FemTracker {
 public:
  /// @param mesh         the object's rest shape, in its own frame (fixed flags = base nodes)
  /// @param T_base_mesh  initial guess of the mesh pose in the robot base frame (refined by the
  ///                     rigid pre-registration of the first frame)
  /// Throws std::invalid_argument for an invalid mesh or configuration.
  FemTracker(const TetMesh& mesh, const Eigen::Isometry3d& T_base_mesh,
             const FemTrackerConfig& config);
  ~FemTracker();
  FemTracker(FemTracker&&) noexcept;
  FemTracker& operator=(FemTracker&&) noexcept;
  FemTracker(const FemTracker&) = delete;
  FemTracker& operator=(const FemTracker&) = delete;

  /// Tracks one frame. `cloud`: the object's points in the robot base frame with their weights;
  /// `camera`: intrinsics and T_base_camera of the frame; `depth`: optionally the frame's full
  /// observed depth image (width·height counts of camera.depth_unit_m; empty = visibility from
  /// the cloud alone). The result stays valid until the next call. Never throws.
  const TrackedFrame& track(const PointCloud& cloud, const CameraModel& camera,
                            std::span<const std::uint16_t> depth = {});

  /// Back to the rest shape at `T_base_mesh`, zero velocity; the next frame re-registers.
  void reset(const Eigen::Isometry3d& T_base_mesh);

  /// The tracked outer surface (triangles over mesh nodes; the fixed base faces excluded).
  [[nodiscard]] const SurfaceMesh& surface() const;
  /// All mesh node positions, robot base frame [m].
  [[nodiscard]] std::span<const Eigen::Vector3d> node_positions() const;
  /// The last frame's result (empty arrays before the first track()).
  [[nodiscard]] const TrackedFrame& last() const;
  /// The rigid pose of the rest mesh found by the last pre-registration.
  [[nodiscard]] const Eigen::Isometry3d& T_base_mesh() const;
  [[nodiscard]] const FemTrackerConfig& config() const;
  [[nodiscard]] std::size_t tet_count() const;
  [[nodiscard]] std::size_t node_count() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace imp::host
