# Segmentation: coarse-to-fine GrabCut of the tracked object (OpenCV inside segmenter.cpp).
imp_library(imp_segmentation
  SOURCES segmenter.cpp
  DEPS imp_host_camera imp_config Eigen3::Eigen
  PRIVATE_DEPS opencv_core opencv_imgproc)
