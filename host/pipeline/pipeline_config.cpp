#include "host/pipeline/pipeline_config.hpp"

namespace imp::host {

void bind(config::Section& s, PipelineOptions& o) {
  s.integer("session_id", o.session_id, {0, std::int64_t{1} << 62},
            "id of the first tracking session; 0: derived from the wall clock");
  s.boolean("publish_without_data", o.publish_without_data,
            "also publish snapshots of frames without usable data (prediction only)");
}

void bind(config::Section& s, PipelineConfig& c) {
  s.table("segmentation", [&](config::Section& t) { bind(t, c.segmentation); },
          "foreground segmentation of the object");
  s.table("point_cloud", [&](config::Section& t) { bind(t, c.point_cloud); },
          "back-projection, voxel filter and outlier removal");
  s.table("object", [&](config::Section& t) { bind(t, c.object); },
          "the object's tetrahedral mesh and its initial pose");
  s.table("tracker", [&](config::Section& t) { bind(t, c.tracker); }, "the FEM tracker");
  s.table("patch", [&](config::Section& t) { bind(t, c.patch); },
          "the surface patch and its canonical spaces");
  s.table("pipeline", [&](config::Section& t) { bind(t, c.pipeline); }, "the pipeline itself");
}

PipelineConfig load_pipeline_config(const std::string& file) {
  PipelineConfig c;
  config::load_file(file, [&](config::Section& s) { bind(s, c); });
  return c;
}

}  // namespace imp::host
