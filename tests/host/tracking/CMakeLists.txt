# The synthetic inflating balloon of the tracker's tests and benchmark, compiled once as a library
# (so with the build type's optimisation: it ray-casts every frame).
add_library(imp_test_synthetic_balloon STATIC synthetic_balloon.cpp)
target_include_directories(imp_test_synthetic_balloon PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(imp_test_synthetic_balloon PUBLIC imp_fem_tracker Eigen3::Eigen)
imp_warnings(imp_test_synthetic_balloon)

# The accuracy runs over many frames are their own test, label accuracy: the sanitizer phase
# of tools/test leaves them out (they run the code the other cases run, 60 s of its time).
set(_fem_accuracy "FemTracker.FollowsAnInflatingHemisphereUnderOcclusion:FemTracker.CurvatureCorrectionRemovesTheInwardBiasOfTheVisibleDome:FemTracker.TheDryRunsStiffnessStillFollowsANonUniformSqueeze")
imp_test(fem_tracker_test SOURCES fem_tracker_test.cpp
  DEPS imp_fem_tracker imp_host_pipeline imp_test_synthetic_balloon LABELS unit TIMEOUT 300 COST 30
  OPTIMIZED
  ARGS --gtest_filter=-${_fem_accuracy})
imp_test(fem_tracker_accuracy_test EXECUTABLE fem_tracker_test LABELS unit accuracy TIMEOUT 300
  COST 30 ARGS --gtest_filter=${_fem_accuracy})
imp_benchmark(fem_tracker_bench SOURCES fem_tracker_bench.cpp
  DEPS imp_fem_tracker imp_test_synthetic_balloon)
imp_test(depth_render_test SOURCES depth_render_test.cpp DEPS imp_fem_tracker LABELS unit)
if(NOT IMP_SANITIZE AND NOT IMP_TSAN)
  imp_test(fem_tracker_fixed_memory_test SOURCES fem_tracker_fixed_memory_test.cpp
    DEPS imp_fem_tracker imp_test_synthetic_balloon imp_test_alloc_guard LABELS fixed_memory)
endif()
