# A ray-cast synthetic RGB-D scene (balloon, table, occluding arm) shared by the perception tests.
add_library(imp_test_synthetic_scene STATIC synthetic_scene.cpp)
target_include_directories(imp_test_synthetic_scene PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(imp_test_synthetic_scene PUBLIC imp_host_camera Eigen3::Eigen)
imp_warnings(imp_test_synthetic_scene)

# The breathing-balloon sequence is its own test, label accuracy: the sanitizer phase of
# tools/test leaves it out (it runs the code the other cases run, 33 s of its time).
set(_segmenter_accuracy "Segmenter.TracksABreathingBalloonBehindTheArmWithIouAbove097")
imp_test(segmenter_test SOURCES segmenter_test.cpp
         DEPS imp_segmentation imp_test_synthetic_scene COST 10 OPTIMIZED
         ARGS --gtest_filter=-${_segmenter_accuracy})
imp_test(segmenter_accuracy_test EXECUTABLE segmenter_test LABELS unit accuracy COST 20
         ARGS --gtest_filter=${_segmenter_accuracy})
imp_benchmark(segmenter_bench SOURCES segmenter_bench.cpp
              DEPS imp_segmentation imp_test_synthetic_scene opencv_core opencv_imgproc)
# Frames from the simulator (MuJoCo world + CPU renderer); the arm sweeps over the balloon.
# Labelled integration: it steps MuJoCo and renders ~200 frames (about 25 s on a loaded machine).
imp_test(segmenter_sim_test SOURCES segmenter_sim_test.cpp
         DEPS imp_segmentation imp_sim LABELS integration TIMEOUT 300 COST 25)
