# Camera sources: the frame and mask types, the FrameSource interface, recorded sequences on disk
# (reader and writer; OpenCV imgcodecs stays inside recording.cpp), calibration files.
imp_library(imp_host_camera
  SOURCES mask.cpp camera_model_config.cpp recording.cpp
  DEPS Eigen3::Eigen imp_config
  PRIVATE_DEPS opencv_core opencv_imgcodecs)
