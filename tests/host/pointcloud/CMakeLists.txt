imp_test(point_cloud_test SOURCES point_cloud_test.cpp
         DEPS imp_host_pointcloud imp_test_synthetic_scene TIMEOUT 60)
imp_benchmark(point_cloud_bench SOURCES point_cloud_bench.cpp
              DEPS imp_host_pointcloud imp_test_synthetic_scene)
