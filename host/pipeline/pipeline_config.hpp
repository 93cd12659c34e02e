// Configuration of the host pipeline: one TOML file with a table per stage.
//
//   [segmentation]  host/segmentation/segmenter.hpp      [point_cloud]  host/pointcloud/point_cloud.hpp
//   [object]        host/mesh/object_mesh.hpp            [tracker]      host/tracking/fem_tracker.hpp
//   [patch]         host/patch/patch_config.hpp          [pipeline]     below
// Every key is optional (the member initialisers are the defaults); unknown keys, wrong types
// and out-of-range values are errors naming the file, key and value (config::ConfigError).
#pragma once

#include <cstdint>
#include <string>

#include "host/mesh/object_mesh.hpp"
#include "host/patch/patch_config.hpp"
#include "host/pointcloud/point_cloud.hpp"
#include "host/segmentation/segmenter.hpp"
#include "host/tracking/fem_tracker.hpp"
#include "shared/config/config.hpp"

namespace imp::host {

/// Options of the pipeline itself (table [pipeline]).
struct PipelineOptions {
  /// Session id of the first tracking session (MeshTopology and every snapshot carry it); it
  /// grows by one at each re-initialisation. 0: derived from CLOCK_REALTIME at construction
  /// (unique across runs, but not reproducible).
  std::int64_t session_id = 1;
  /// Publish a snapshot also for frames the tracker could not fit (kNoData: the surface only
  /// followed the prediction and elastic forces; visible_fraction says so).
  bool publish_without_data = true;
};

struct PipelineConfig {
  /// The stages' defaults, except that segmentation starts from the base-frame box around the
  /// simulated balloon (SegmentationPrior::Kind::kBaseBox) rather than the whole image.
  PipelineConfig() { segmentation.prior.kind = SegmentationPrior::Kind::kBaseBox; }

  SegmentationConfig segmentation;
  PointCloudConfig point_cloud;
  ObjectMeshConfig object;
  FemTrackerConfig tracker;
  PatchConfig patch;
  PipelineOptions pipeline;
};

void bind(config::Section& s, PipelineOptions& o);
void bind(config::Section& s, PipelineConfig& c);

/// Reads a pipeline configuration file. @throws config::ConfigError
[[nodiscard]] PipelineConfig load_pipeline_config(const std::string& file);

}  // namespace imp::host
