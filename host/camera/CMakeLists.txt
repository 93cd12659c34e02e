# Camera sources: the frame type, recorded sequences on disk, the simulator.
imp_library(imp_host_camera DEPS Eigen3::Eigen)
