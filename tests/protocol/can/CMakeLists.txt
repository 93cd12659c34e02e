imp_test(can_frame_test SOURCES can_frame_test.cpp DEPS imp_can_codec)
imp_test(mit_frame_test SOURCES mit_frame_test.cpp DEPS imp_can_codec)
imp_benchmark(mit_frame_bench SOURCES mit_frame_bench.cpp DEPS imp_can_codec)
