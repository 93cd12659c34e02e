# The compact mesh snapshot codec (encode on the host, decode on the target). Eigen + protocol.
imp_library(imp_snapshot_codec
  SOURCES snapshot_codec.cpp
  DEPS imp_protocol imp_geometry Eigen3::Eigen)
