# Camera sources: the frame and mask types, the FrameSource interface, recorded sequences on disk
# (reader and writer; OpenCV imgcodecs stays inside recording.cpp), calibration files.
imp_library(imp_host_camera
  SOURCES mask.cpp camera_model_config.cpp recording.cpp
  DEPS Eigen3::Eigen imp_config
  PRIVATE_DEPS opencv_core opencv_imgcodecs)
# The simulated camera over DDS (rt/imp/camera/frame): the publisher `imp sim` runs and the
# frame source `imp host --source dds` reads.
if(IMP_WITH_DDS)
  imp_library(imp_host_dds_camera SOURCES dds_camera.cpp
              DEPS imp_host_camera imp_shared_dds imp_rt)
endif()
