# The host's snapshot builder: header fields from the pipeline around the shared codec.
imp_library(imp_snapshot_builder
  SOURCES snapshot_builder.cpp
  DEPS imp_snapshot_codec imp_geometry)
