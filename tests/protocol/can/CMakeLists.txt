imp_test(can_frame_test SOURCES can_frame_test.cpp DEPS imp_can_codec)
imp_test(mit_frame_test SOURCES mit_frame_test.cpp DEPS imp_can_codec)
imp_benchmark(mit_frame_bench SOURCES mit_frame_bench.cpp DEPS imp_can_codec)
# libFuzzer (IMP_FUZZ, clang): the MIT decoder on arbitrary SocketCAN frame images.
imp_fuzz(mit_decode_fuzz SOURCES mit_decode_fuzz.cpp DEPS imp_can_codec
         CORPUS ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_corpus INSTRUMENT imp_can_codec)
