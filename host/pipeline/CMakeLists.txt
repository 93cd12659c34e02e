# The host pipeline: segmentation → point cloud → FEM tracking → patch/DEM → snapshot, in one
# thread (deterministic) or overlapped on two.
imp_library(imp_host_pipeline
  SOURCES pipeline_config.cpp pipeline.cpp overlapped_pipeline.cpp snapshot_file.cpp
  DEPS imp_segmentation imp_host_pointcloud imp_fem_tracker imp_tetmesh imp_patch
       imp_snapshot_builder imp_snapshot_codec imp_host_camera imp_config Threads::Threads)
