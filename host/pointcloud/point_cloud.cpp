#include "host/pointcloud/point_cloud.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>

#include <pcl/filters/statistical_outlier_removal.h>
#include <pcl/filters/voxel_grid.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

namespace imp::host {
namespace {

void require(bool ok, const std::string& field, const std::string& what) {
  if (!ok) throw std::invalid_argument("PointCloudConfig." + field + ": " + what);
}

std::string size_text(int w, int h) {
  return std::to_string(w) + "x" + std::to_string(h);
}

}  // namespace

void bind(config::Section& s, PointCloudConfig& c) {
  s.number("min_depth_m", c.min_depth_m, {0.0, 100.0}, "m",
           "depth nearer than this is ignored (sensor minimum range)");
  s.number("max_depth_m", c.max_depth_m, {0.0, 100.0}, "m",
           "depth farther than this is ignored (sensor maximum range)");
  s.number("voxel_size_m", c.voxel_size_m, {0.0, 1.0}, "m",
           "edge of the voxel filter's cubes (0: no voxel filter)");
  s.integer_as("outlier_neighbours", c.outlier_neighbours, {0, 1000},
               "k of the statistical outlier removal (0: no outlier removal)");
  s.number("outlier_stddev_mul", c.outlier_stddev_mul, {0.0, 100.0}, "",
           "a point is an outlier when its mean k-neighbour distance exceeds the cloud's mean "
           "by this many standard deviations");
  static constexpr std::array<std::pair<PointCloudConfig::OutlierSearch, std::string_view>, 2>
      kSearches{{{PointCloudConfig::OutlierSearch::kGrid, "grid"},
                 {PointCloudConfig::OutlierSearch::kKdTree, "kdtree"}}};
  s.enumeration("outlier_search", c.outlier_search, kSearches,
                "neighbour search of the outlier removal: grid (hash grid, fast) or kdtree (PCL's "
                "StatisticalOutlierRemoval, exact k nearest)");
  s.number("outlier_cell_m", c.outlier_cell_m, {0.0, 1.0}, "m",
           "cell size of the grid search (0: twice voxel_size_m, 6 mm without voxels)");
  s.number("contour_falloff_px", c.contour_falloff_px, {0.0, 1000.0}, "px",
           "distance from the mask contour at which a point's weight reaches 1 (0: all 1)");
  s.number("tool_clearance_m", c.tool_clearance_m, {0.0, 0.5}, "m",
           "points nearer than this to the robot's tool position (when the host knows it) are "
           "dropped: the tool, pixels mixed with it, the surface it presses in (0: kept)");
  s.number("min_weight", c.min_weight, {0.0, 1.0}, "",
           "points lighter than this are dropped before voxel filtering");
  if (s.reading() && !(c.min_depth_m < c.max_depth_m)) {
    s.fail("max_depth_m", "empty depth range: expected min_depth_m < max_depth_m");
  }
}

struct PointCloudBuilder::Impl {
  cv::Mat distance;  // CV_32F, the mask ROI's distance transform [px]
  pcl::PointCloud<pcl::PointXYZ>::Ptr raw{new pcl::PointCloud<pcl::PointXYZ>};
  pcl::PointCloud<pcl::PointXYZ>::Ptr voxelled{new pcl::PointCloud<pcl::PointXYZ>};
  std::vector<float> raw_weight;
  std::vector<std::uint32_t> raw_pixel;
  std::vector<float> voxel_weight;  // per voxel: sum of weights, then the mean
  std::vector<std::uint32_t> voxel_count;
  std::vector<float> voxel_best_d2;  // squared distance of the representative to the centroid
  std::vector<std::uint32_t> voxel_pixel;
  pcl::Indices kept;
  // Grid outlier search: cell of each point, cell start offsets, points ordered by cell.
  std::vector<std::uint32_t> point_cell, start, fill, order;
  std::vector<float> d2, certain;
  std::vector<float> block_x, block_y, block_z;  // the candidates of one cell's points
  std::vector<std::uint32_t> pending;
  std::vector<float> mean_distance;

  void grid_outliers(const pcl::PointCloud<pcl::PointXYZ>& cloud, double cell, std::size_t k,
                     double stddev_mul);
  pcl::VoxelGrid<pcl::PointXYZ> grid;
  pcl::StatisticalOutlierRemoval<pcl::PointXYZ> sor;
};

// Statistical outlier removal with the neighbours searched in a grid (see the header): the points
// are counting-sorted into the dense cells of their bounding box. The points of one cell share
// their candidates: the points of the cells within Chebyshev distance r of it (ring r covers
// every point within r cells of any point of the cell), gathered once per cell into contiguous
// arrays and grown ring by ring, r = 0..kMaxRings, until each point of the cell has k candidates
// that are certainly its nearest (within r cells) or the last ring is reached (the missing ones
// then count as that far). The statistic is that of a per-point search; this only shares the
// cell visits and keeps the distance loop over contiguous floats. Fills m.kept with the
// inliers' indices, in order.
void PointCloudBuilder::Impl::grid_outliers(const pcl::PointCloud<pcl::PointXYZ>& cloud,
                                            double cell, std::size_t k, double stddev_mul) {
  constexpr int kMaxRings = 4;
  constexpr std::int64_t kMaxCells = std::int64_t{1} << 22;
  const std::size_t n = cloud.size();
  Eigen::Vector3f lo = cloud[0].getVector3fMap();
  Eigen::Vector3f hi = lo;
  for (const auto& p : cloud) {
    lo = lo.cwiseMin(p.getVector3fMap());
    hi = hi.cwiseMax(p.getVector3fMap());
  }
  // Coarser cells if the box would need too many (a cloud spread over metres).
  std::array<std::int64_t, 3> dims{};
  for (;;) {
    for (int a = 0; a < 3; ++a) {
      dims[static_cast<std::size_t>(a)] = static_cast<std::int64_t>((hi(a) - lo(a)) / cell) + 1;
    }
    if (dims[0] * dims[1] * dims[2] <= kMaxCells) break;
    cell *= 2.0;
  }
  const auto inv = static_cast<float>(1.0 / cell);
  auto coord = [&](float v, int a) {
    return std::clamp(static_cast<std::int64_t>((v - lo(a)) * inv), std::int64_t{0},
                      dims[static_cast<std::size_t>(a)] - 1);
  };
  auto cell_of = [&](std::int64_t i, std::int64_t j, std::int64_t l) {
    return static_cast<std::size_t>((l * dims[1] + j) * dims[0] + i);
  };
  const auto cells = static_cast<std::size_t>(dims[0] * dims[1] * dims[2]);
  start.assign(cells + 1, 0);
  point_cell.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    const auto& p = cloud[i];
    point_cell[i] =
        static_cast<std::uint32_t>(cell_of(coord(p.x, 0), coord(p.y, 1), coord(p.z, 2)));
    ++start[point_cell[i] + 1];
  }
  for (std::size_t c = 0; c < cells; ++c)
    start[c + 1] += start[c];
  order.resize(n);
  fill.assign(start.begin(), start.end() - 1);
  for (std::size_t i = 0; i < n; ++i)
    order[fill[point_cell[i]]++] = static_cast<std::uint32_t>(i);

  mean_distance.resize(n);
  const auto cell_f = static_cast<float>(cell);
  for (std::size_t c = 0; c < cells; ++c) {
    const std::uint32_t first = start[c];
    const std::uint32_t last = start[c + 1];
    if (first == last) continue;
    const std::int64_t ci = static_cast<std::int64_t>(c % static_cast<std::size_t>(dims[0]));
    const std::int64_t cj = static_cast<std::int64_t>(
        c / static_cast<std::size_t>(dims[0]) % static_cast<std::size_t>(dims[1]));
    const std::int64_t cl = static_cast<std::int64_t>(
        c / static_cast<std::size_t>(dims[0] * dims[1]));
    block_x.clear();
    block_y.clear();
    block_z.clear();
    pending.assign(order.begin() + first, order.begin() + last);
    for (int r = 0; r <= kMaxRings && !pending.empty(); ++r) {
      // Add the shell of cells at Chebyshev distance exactly r to the block.
      for (std::int64_t l = cl - r; l <= cl + r; ++l) {
        if (l < 0 || l >= dims[2]) continue;
        for (std::int64_t j = cj - r; j <= cj + r; ++j) {
          if (j < 0 || j >= dims[1]) continue;
          const bool face = std::abs(l - cl) == r || std::abs(j - cj) == r;
          const std::int64_t step = face ? 1 : 2 * std::max<std::int64_t>(r, 1);
          for (std::int64_t ii = ci - r; ii <= ci + r; ii += step) {
            if (ii < 0 || ii >= dims[0]) continue;
            const std::size_t b = cell_of(ii, j, l);
            for (std::uint32_t q = start[b]; q < start[b + 1]; ++q) {
              const auto& p = cloud[order[q]];
              block_x.push_back(p.x);
              block_y.push_back(p.y);
              block_z.push_back(p.z);
            }
          }
        }
      }
      // Every point within r cells of the cell's points is in the block: which of them now
      // have k certain neighbours?
      const float reach2 = (static_cast<float>(r) * cell_f) * (static_cast<float>(r) * cell_f);
      const bool last_ring = r == kMaxRings;
      std::size_t still = 0;
      for (const std::uint32_t i : pending) {
        // Squared distances to the whole block, the certain ones (within the reach) packed at
        // the front of `certain`. The point itself is in the block, at distance 0: it is counted
        // and later skipped as the first of the sorted distances (any other point at distance 0
        // has the same value, so the sum does not depend on which zero is skipped).
        const float px = cloud[i].x;
        const float py = cloud[i].y;
        const float pz = cloud[i].z;
        const std::size_t m = block_x.size();
        d2.resize(m);
        certain.resize(m);
        std::size_t within = 0;
        for (std::size_t q = 0; q < m; ++q) {
          const float dx = block_x[q] - px;
          const float dy = block_y[q] - py;
          const float dz = block_z[q] - pz;
          const float d = dx * dx + dy * dy + dz * dz;
          d2[q] = d;
          certain[within] = d;
          within += d <= reach2 ? 1 : 0;
        }
        if (within < k + 1 && !last_ring) {
          pending[still++] = i;
          continue;
        }
        // The k nearest (and the point itself): among the certain ones when there are k of
        // them, else among all the candidates (the last ring), the missing ones counted at the
        // reach.
        float* pool = within >= k + 1 ? certain.data() : d2.data();
        const std::size_t pool_n = within >= k + 1 ? within : m;
        const std::size_t take = std::min(k + 1, pool_n);
        std::nth_element(pool, pool + static_cast<std::ptrdiff_t>(take - 1), pool + pool_n);
        std::sort(pool, pool + static_cast<std::ptrdiff_t>(take));
        double sum = 0.0;
        const float cap = static_cast<float>(r) * cell_f;
        for (std::size_t q = 1; q < take; ++q)
          sum += std::min(std::sqrt(pool[q]), std::max(cap, 0.0F));
        sum += static_cast<double>(k + 1 - take) * cap;  // unseen neighbours: at least that far
        mean_distance[i] = static_cast<float>(sum / static_cast<double>(k));
      }
      pending.resize(still);
    }
  }
  double mean = 0.0;
  for (const float d : mean_distance)
    mean += d;
  mean /= static_cast<double>(n);
  double var = 0.0;
  for (const float d : mean_distance)
    var += (d - mean) * (d - mean);
  const double stddev = std::sqrt(var / static_cast<double>(n > 1 ? n - 1 : 1));
  const double threshold = mean + stddev_mul * stddev;
  kept.clear();
  for (std::size_t i = 0; i < n; ++i) {
    if (mean_distance[i] <= threshold) kept.push_back(static_cast<pcl::index_t>(i));
  }
}

PointCloudBuilder::PointCloudBuilder(const PointCloudConfig& config) : config_(config) {
  const auto& c = config_;
  require(std::isfinite(c.min_depth_m) && c.min_depth_m >= 0.0, "min_depth_m", "must be >= 0");
  require(std::isfinite(c.max_depth_m) && c.min_depth_m < c.max_depth_m, "max_depth_m",
          "expected min_depth_m < max_depth_m");
  require(std::isfinite(c.voxel_size_m) && c.voxel_size_m >= 0.0, "voxel_size_m",
          "must be >= 0 (0: no voxel filter)");
  require(c.voxel_size_m == 0.0 || c.voxel_size_m >= 1e-5, "voxel_size_m",
          "below 0.01 mm (PCL's voxel grid would overflow its index)");
  require(c.outlier_neighbours >= 0, "outlier_neighbours", "must be >= 0 (0: no removal)");
  require(std::isfinite(c.outlier_stddev_mul) && c.outlier_stddev_mul >= 0.0, "outlier_stddev_mul",
          "must be >= 0");
  require(std::isfinite(c.contour_falloff_px) && c.contour_falloff_px >= 0.0, "contour_falloff_px",
          "must be >= 0");
  require(c.min_weight >= 0.0 && c.min_weight <= 1.0, "min_weight", "expected [0, 1]");
  require(std::isfinite(c.tool_clearance_m) && c.tool_clearance_m >= 0.0, "tool_clearance_m",
          "must be >= 0 (0: no clearance)");
  require(std::isfinite(c.outlier_cell_m) && c.outlier_cell_m >= 0.0, "outlier_cell_m",
          "must be >= 0 (0: twice voxel_size_m)");
  impl_ = std::make_unique<Impl>();
  if (c.voxel_size_m > 0.0) {
    const auto leaf = static_cast<float>(c.voxel_size_m);
    impl_->grid.setLeafSize(leaf, leaf, leaf);
    impl_->grid.setSaveLeafLayout(true);
  }
  if (c.outlier_neighbours > 0) {
    impl_->sor.setMeanK(c.outlier_neighbours);
    impl_->sor.setStddevMulThresh(c.outlier_stddev_mul);
  }
}

PointCloudBuilder::~PointCloudBuilder() = default;
PointCloudBuilder::PointCloudBuilder(PointCloudBuilder&&) noexcept = default;
PointCloudBuilder& PointCloudBuilder::operator=(PointCloudBuilder&&) noexcept = default;

PointCloudStats PointCloudBuilder::build(const RgbdFrame& frame, const Mask& mask,
                                         const CameraModel& camera, PointCloud& out) {
  Impl& m = *impl_;
  const auto& c = config_;
  const auto& k = camera.intrinsics;
  const int w = k.width;
  const int h = k.height;
  const std::size_t n =
      static_cast<std::size_t>(std::max(w, 0)) * static_cast<std::size_t>(std::max(h, 0));
  if (mask.width != w || mask.height != h || mask.data.size() != n) {
    throw std::invalid_argument("build_point_cloud: frame " + std::to_string(frame.sequence) +
                                ": the mask is " + size_text(mask.width, mask.height) +
                                ", the camera's image " + size_text(w, h));
  }
  if (frame.depth.size() != n) {
    throw std::invalid_argument("build_point_cloud: frame " + std::to_string(frame.sequence) +
                                " holds " + std::to_string(frame.depth.size()) +
                                " depth samples, expected " + std::to_string(n) + " for " +
                                size_text(w, h));
  }
  if (!(camera.depth_unit_m > 0.0) || !(k.fx > 0.0) || !(k.fy > 0.0)) {
    throw std::invalid_argument("build_point_cloud: frame " + std::to_string(frame.sequence) +
                                ": camera model with non-positive focal length or depth unit");
  }

  out.clear();
  out.capture_time_ns = frame.capture_time_ns;
  PointCloudStats stats;
  m.raw->clear();
  m.raw_weight.clear();
  m.raw_pixel.clear();

  const cv::Mat mask_img(h, w, CV_8UC1, const_cast<std::uint8_t*>(mask.data.data()));
  const cv::Rect box = cv::boundingRect(mask_img);
  if (box.area() == 0) return stats;

  // Distance of each object pixel to the nearest non-object pixel, computed on the mask's
  // bounding box grown by one pixel (so the box's outer ring is background wherever the image
  // allows; where the object touches the image border, the border is not a contour).
  const bool weighted = c.contour_falloff_px > 0.0;
  const cv::Rect roi =
      cv::Rect(box.x - 1, box.y - 1, box.width + 2, box.height + 2) & cv::Rect(0, 0, w, h);
  if (weighted) {
    cv::distanceTransform(mask_img(roi), m.distance, cv::DIST_L2, cv::DIST_MASK_PRECISE, CV_32F);
  }
  const double inv_falloff = weighted ? 1.0 / c.contour_falloff_px : 0.0;

  const Eigen::Matrix3d R = camera.T_base_camera.linear();
  const Eigen::Vector3d t = camera.T_base_camera.translation();
  const bool clear_tool = c.tool_clearance_m > 0.0 && frame.tool_position_m.has_value() &&
                          frame.tool_position_m->allFinite();
  stats.tool_cleared = clear_tool;
  const Eigen::Vector3d tool = clear_tool ? *frame.tool_position_m : Eigen::Vector3d::Zero();
  const double clearance_sq = c.tool_clearance_m * c.tool_clearance_m;
  const double unit = camera.depth_unit_m;
  for (int v = roi.y; v < roi.y + roi.height; ++v) {
    const std::size_t row = static_cast<std::size_t>(v) * static_cast<std::size_t>(w);
    const std::uint8_t* mrow = mask.data.data() + row;
    const std::uint16_t* drow = frame.depth.data() + row;
    const float* dist = weighted ? m.distance.ptr<float>(v - roi.y) : nullptr;
    const double y_over_z = (v - k.cy) / k.fy;
    for (int u = roi.x; u < roi.x + roi.width; ++u) {
      if (mrow[u] == 0) continue;
      ++stats.masked_pixels;
      if (drow[u] == 0) continue;
      const double z = drow[u] * unit;
      if (z < c.min_depth_m || z > c.max_depth_m) continue;
      const float weight =
          weighted ? static_cast<float>(std::min(1.0, dist[u - roi.x] * inv_falloff)) : 1.0F;
      if (weight < c.min_weight) continue;
      const Eigen::Vector3d p_camera((u - k.cx) / k.fx * z, y_over_z * z, z);
      const Eigen::Vector3d p_base = R * p_camera + t;
      if (clear_tool && (p_base - tool).squaredNorm() < clearance_sq) {
        ++stats.near_tool;
        continue;
      }
      m.raw->push_back(pcl::PointXYZ(static_cast<float>(p_base.x()), static_cast<float>(p_base.y()),
                                     static_cast<float>(p_base.z())));
      m.raw_weight.push_back(weight);
      m.raw_pixel.push_back(static_cast<std::uint32_t>(row + static_cast<std::size_t>(u)));
    }
  }
  stats.back_projected = m.raw->size();
  if (m.raw->empty()) return stats;

  // Voxel filter; the leaf layout maps every raw point to its output voxel.
  pcl::PointCloud<pcl::PointXYZ>::Ptr cloud = m.raw;
  std::vector<float>* weights = &m.raw_weight;
  std::vector<std::uint32_t>* pixels = &m.raw_pixel;
  if (c.voxel_size_m > 0.0) {
    m.grid.setInputCloud(m.raw);
    m.grid.filter(*m.voxelled);
    const std::size_t nv = m.voxelled->size();
    m.voxel_weight.assign(nv, 0.0F);
    m.voxel_count.assign(nv, 0);
    m.voxel_best_d2.assign(nv, std::numeric_limits<float>::infinity());
    m.voxel_pixel.assign(nv, 0);
    for (std::size_t i = 0; i < m.raw->size(); ++i) {
      const pcl::PointXYZ& p = (*m.raw)[i];
      const int j = m.grid.getCentroidIndex(p);
      if (j < 0 || static_cast<std::size_t>(j) >= nv) continue;
      const auto jj = static_cast<std::size_t>(j);
      const pcl::PointXYZ& q = (*m.voxelled)[jj];
      const float d2 = (p.getVector3fMap() - q.getVector3fMap()).squaredNorm();
      m.voxel_weight[jj] += m.raw_weight[i];
      ++m.voxel_count[jj];
      if (d2 < m.voxel_best_d2[jj]) {
        m.voxel_best_d2[jj] = d2;
        m.voxel_pixel[jj] = m.raw_pixel[i];
      }
    }
    for (std::size_t j = 0; j < nv; ++j) {
      m.voxel_weight[j] =
          m.voxel_count[j] ? m.voxel_weight[j] / static_cast<float>(m.voxel_count[j]) : 0.0F;
    }
    cloud = m.voxelled;
    weights = &m.voxel_weight;
    pixels = &m.voxel_pixel;
  }
  stats.after_voxel = cloud->size();

  // Statistical outlier removal (needs more points than neighbours to mean over).
  m.kept.clear();
  const auto count = cloud->size();
  if (c.outlier_neighbours > 0 && count > static_cast<std::size_t>(c.outlier_neighbours)) {
    if (c.outlier_search == PointCloudConfig::OutlierSearch::kKdTree) {
      m.sor.setInputCloud(cloud);
      m.sor.filter(m.kept);
    } else {
      const double cell = c.outlier_cell_m > 0.0
                              ? c.outlier_cell_m
                              : (c.voxel_size_m > 0.0 ? 2.0 * c.voxel_size_m : 0.006);
      m.grid_outliers(*cloud, cell, static_cast<std::size_t>(c.outlier_neighbours),
                      c.outlier_stddev_mul);
    }
  } else {
    m.kept.resize(count);
    for (std::size_t i = 0; i < count; ++i)
      m.kept[i] = static_cast<pcl::index_t>(i);
  }
  stats.outliers_removed = count - m.kept.size();

  out.points.reserve(m.kept.size());
  out.weights.reserve(m.kept.size());
  out.pixels.reserve(m.kept.size());
  for (const pcl::index_t i : m.kept) {
    const auto ii = static_cast<std::size_t>(i);
    out.points.push_back((*cloud)[ii].getVector3fMap());
    out.weights.push_back((*weights)[ii]);
    out.pixels.push_back((*pixels)[ii]);
  }
  return stats;
}

PointCloudStats build_point_cloud(const RgbdFrame& frame, const Mask& mask,
                                  const CameraModel& camera, const PointCloudConfig& config,
                                  PointCloud& out) {
  PointCloudBuilder builder(config);
  return builder.build(frame, mask, camera, out);
}

}  // namespace imp::host
