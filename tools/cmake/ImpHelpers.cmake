# Helpers every part's CMakeLists.txt uses, so that warnings, include roots and test labels are
# the same everywhere.
#
#   imp_library(<name> [SOURCES ...] [DEPS ...] [PRIVATE_DEPS ...])
#   imp_executable(<name> SOURCES ... [DEPS ...])
#   imp_test(<name> SOURCES ... [DEPS ...] [LABELS unit|fixed_memory|integration|tsan|...]
#            [TIMEOUT seconds] [ARGS ...])
#            [RESOURCE_LOCK dds]  — never at the same time as another test holding the lock
#            (tests that talk on the loopback DDS domain would hear each other's samples)
#            [COST seconds]  — about how long it runs: ctest starts the longest first, so a
#            long test does not begin last and run alone at the end
#            [OPTIMIZED]  — the test computes much in its own code: it keeps the build type's
#            flags when IMP_TEST_CXX_FLAGS lowers the others' optimisation (and so does not
#            share their precompiled header)
#   imp_test(<name> EXECUTABLE <test> ARGS --gtest_filter=... [LABELS ...] [TIMEOUT ...])
#            — a second ctest entry for some cases of an existing test executable
#   imp_benchmark(<name> SOURCES ... [DEPS ...])
#   imp_fuzz(<name> SOURCES ... [DEPS ...] CORPUS <dir> [INSTRUMENT <libraries>...])
#            — with IMP_FUZZ (clang): a libFuzzer target and a bounded ctest run <name>_run
#              (10^5 executions from the seed corpus, label fuzz)
#   imp_add_subdirectories()  — adds every immediate subdirectory holding a CMakeLists.txt
#
# Include paths are rooted at the repository: #include "shared/geometry/mesh_model.hpp".
#
# With IMP_TEST_PCH (GCC; clang but in the fuzz build) every test executable reuses one
# precompiled header of gtest, Eigen and the common standard headers (imp_test_pch below), which
# saves 2–3 s of parsing per test TU.
#
# IMP_TEST_CXX_FLAGS are added, after the build type's flags, to the test executables' own
# sources and their precompiled header only: tools/test builds the test harness at -O0 in the
# release and ASan phases, which compiles about a quarter faster, while the libraries under test
# keep the build type's optimisation. Tests marked OPTIMIZED are left alone.


set(IMP_WARNING_FLAGS
    -Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wnon-virtual-dtor -Woverloaded-virtual
    -Wcast-align -Wimplicit-fallthrough -Wmissing-declarations)
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  # GCC 12 reports false "may be used uninitialized" inside Eigen's SSE loads of fixed-size
  # vectors (a known GCC 12 issue with Eigen); the warning stays on under clang.
  # GCC 12's -Wrestrict, -Warray-bounds and -Wstringop-overflow also fire inside libstdc++'s
  # std::string at -O2 (GCC PRs 105329, 105651); they are kept off for GCC 12 only.
  # -Wdangling-pointer stays on: it caught Eigen expressions returned through `auto` lambdas
  # that referred to temporaries.
  list(APPEND IMP_WARNING_FLAGS -Wno-maybe-uninitialized)
  if(CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
    list(APPEND IMP_WARNING_FLAGS -Wno-restrict -Wno-array-bounds -Wno-stringop-overflow)
  endif()
endif()
if(CMAKE_UNITY_BUILD AND CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  # A unity build #includes each .cpp into a generated one, so GCC takes a private type of a
  # .cpp (in its anonymous namespace) used by a member of its pimpl for a header's type.
  list(APPEND IMP_WARNING_FLAGS -Wno-subobject-linkage)
endif()
if(IMP_WERROR)
  list(APPEND IMP_WARNING_FLAGS -Werror)
endif()

set(IMP_TEST_CXX_FLAGS "" CACHE STRING
    "Extra flags for the test executables' own sources, e.g. -O0 (libraries keep the build type's)")
separate_arguments(_imp_test_cxx_flags UNIX_COMMAND "${IMP_TEST_CXX_FLAGS}")

# Precompiled headers are shared between targets with GCC, and with clang outside the fuzz build
# (its libFuzzer instrumentation differs between targets, and clang refuses a PCH built with
# other instrumentation).
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" OR
   (CMAKE_CXX_COMPILER_ID STREQUAL "Clang" AND NOT IMP_FUZZ))
  set(_imp_can_share_pch ON)
else()
  set(_imp_can_share_pch OFF)
endif()

function(imp_warnings target)
  target_compile_options(${target} PRIVATE ${IMP_WARNING_FLAGS})
endfunction()

# The carrier of the libraries' precompiled header (Eigen and the common standard headers), a
# static library so that it is compiled with -fPIC like them.
function(_imp_lib_pch_carrier)
  if(TARGET imp_lib_pch)
    return()
  endif()
  set(src ${PROJECT_BINARY_DIR}/imp_lib_pch.cpp)
  if(NOT EXISTS ${src})
    file(WRITE ${src} "// carrier of the libraries' precompiled header\n")
  endif()
  add_library(imp_lib_pch STATIC EXCLUDE_FROM_ALL ${src})
  target_link_libraries(imp_lib_pch PRIVATE Eigen3::Eigen)
  target_include_directories(imp_lib_pch PRIVATE ${PROJECT_SOURCE_DIR})
  imp_warnings(imp_lib_pch)
  target_precompile_headers(imp_lib_pch PRIVATE
    <Eigen/Core> <Eigen/Geometry>
    <algorithm> <array> <cmath> <cstddef> <cstdint> <cstdio> <cstring> <functional> <limits>
    <memory> <optional> <span> <sstream> <stdexcept> <string> <string_view> <utility> <vector>)
endfunction()

function(imp_library name)
  cmake_parse_arguments(A "" "" "SOURCES;DEPS;PRIVATE_DEPS" ${ARGN})
  if(A_SOURCES)
    add_library(${name} STATIC ${A_SOURCES})
    target_include_directories(${name} PUBLIC ${PROJECT_SOURCE_DIR} ${PROJECT_BINARY_DIR}/generated)
    target_link_libraries(${name} PUBLIC ${A_DEPS} PRIVATE ${A_PRIVATE_DEPS})
    imp_warnings(${name})
    if(IMP_LIB_PCH AND _imp_can_share_pch)
      _imp_lib_pch_carrier()
      target_precompile_headers(${name} REUSE_FROM imp_lib_pch)
    endif()
  else()
    add_library(${name} INTERFACE)
    target_include_directories(${name} INTERFACE ${PROJECT_SOURCE_DIR}
                                                 ${PROJECT_BINARY_DIR}/generated)
    target_link_libraries(${name} INTERFACE ${A_DEPS})
  endif()
endfunction()

function(imp_executable name)
  cmake_parse_arguments(A "" "" "SOURCES;DEPS" ${ARGN})
  add_executable(${name} ${A_SOURCES})
  target_link_libraries(${name} PRIVATE ${A_DEPS})
  imp_warnings(${name})
endfunction()

# The carrier of the tests' precompiled header. An executable, so that it is compiled with -fPIE
# like the tests (GCC refuses a PCH built with -fPIC there), with the tests' warnings, include
# root and gtest/Eigen usage requirements; the sanitizer flags are global. GCC ignores a PCH
# whose flags differ, and CMake adds -Winvalid-pch, so with -Werror a mismatch fails the build
# instead of silently parsing the headers again.
function(_imp_test_pch_carrier)
  if(TARGET imp_test_pch)
    return()
  endif()
  set(src ${PROJECT_BINARY_DIR}/imp_test_pch.cpp)
  if(NOT EXISTS ${src})
    file(WRITE ${src} "int main() { return 0; }\n")
  endif()
  add_executable(imp_test_pch EXCLUDE_FROM_ALL ${src})
  target_link_libraries(imp_test_pch PRIVATE GTest::gtest GTest::gmock Eigen3::Eigen)
  target_include_directories(imp_test_pch PRIVATE ${PROJECT_SOURCE_DIR})
  imp_warnings(imp_test_pch)
  target_compile_options(imp_test_pch PRIVATE ${_imp_test_cxx_flags})
  target_precompile_headers(imp_test_pch PRIVATE
    <gtest/gtest.h> <Eigen/Dense>
    <algorithm> <array> <atomic> <chrono> <cmath> <cstdint> <cstdio> <cstdlib> <cstring>
    <filesystem> <fstream> <functional> <limits> <memory> <numbers> <optional> <random>
    <sstream> <string> <string_view> <thread> <utility> <vector>)
endfunction()

function(imp_test name)
  cmake_parse_arguments(A "NO_MAIN;OPTIMIZED" "TIMEOUT;EXECUTABLE;RESOURCE_LOCK;COST"
                        "SOURCES;DEPS;LABELS;ARGS" ${ARGN})
  if(A_EXECUTABLE)
    # Another selection of an existing test executable's cases: nothing more to compile.
    add_test(NAME ${name} COMMAND ${A_EXECUTABLE} ${A_ARGS})
  else()
    add_executable(${name} ${A_SOURCES})
    if(A_NO_MAIN)
      target_link_libraries(${name} PRIVATE ${A_DEPS} GTest::gtest GTest::gmock)
    else()
      target_link_libraries(${name} PRIVATE ${A_DEPS} GTest::gtest GTest::gmock GTest::gtest_main)
    endif()
    target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR})
    imp_warnings(${name})
    set(shares_pch ON)
    if(NOT A_OPTIMIZED)
      target_compile_options(${name} PRIVATE ${_imp_test_cxx_flags})
    elseif(_imp_test_cxx_flags)
      set(shares_pch OFF)  # its flags differ from the precompiled header's
    endif()
    if(IMP_TEST_PCH AND shares_pch AND _imp_can_share_pch)
      _imp_test_pch_carrier()
      target_precompile_headers(${name} REUSE_FROM imp_test_pch)
    endif()
    add_test(NAME ${name} COMMAND ${name} ${A_ARGS})
  endif()
  if(NOT A_LABELS)
    set(A_LABELS unit)
  endif()
  if(NOT A_TIMEOUT)
    set(A_TIMEOUT 300)
  endif()
  set(env "IMP_SOURCE_DIR=${PROJECT_SOURCE_DIR}"
          "CYCLONEDDS_URI=file://${PROJECT_SOURCE_DIR}/protocol/dds/cyclonedds-loopback.xml")
  set_tests_properties(${name} PROPERTIES LABELS "${A_LABELS}" TIMEOUT ${A_TIMEOUT}
                       ENVIRONMENT "${env}")
  if(A_RESOURCE_LOCK)
    set_tests_properties(${name} PROPERTIES RESOURCE_LOCK ${A_RESOURCE_LOCK})
  endif()
  if(A_COST)
    set_tests_properties(${name} PROPERTIES COST ${A_COST})
  endif()
endfunction()

function(imp_benchmark name)
  cmake_parse_arguments(A "" "" "SOURCES;DEPS" ${ARGN})
  if(NOT IMP_BUILD_BENCHMARKS)
    return()
  endif()
  add_executable(${name} ${A_SOURCES})
  target_link_libraries(${name} PRIVATE ${A_DEPS} benchmark::benchmark)
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR})
  imp_warnings(${name})
endfunction()

function(imp_fuzz name)
  cmake_parse_arguments(A "" "CORPUS" "SOURCES;DEPS;INSTRUMENT" ${ARGN})
  if(NOT IMP_FUZZ)
    return()
  endif()
  set(flags -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined)
  add_executable(${name} ${A_SOURCES})
  target_link_libraries(${name} PRIVATE ${A_DEPS})
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR})
  target_compile_options(${name} PRIVATE ${flags})
  target_link_options(${name} PRIVATE -fsanitize=fuzzer,address,undefined)
  imp_warnings(${name})
  # Coverage and sanitizers inside the code under test too (a fuzz build tree is for fuzzing).
  foreach(lib ${A_INSTRUMENT})
    get_target_property(type ${lib} TYPE)
    if(NOT type STREQUAL "INTERFACE_LIBRARY")
      target_compile_options(${lib} PRIVATE -fsanitize=fuzzer-no-link,address,undefined)
    endif()
  endforeach()
  set(work ${CMAKE_CURRENT_BINARY_DIR}/${name}_work)
  file(MAKE_DIRECTORY ${work})
  add_test(NAME ${name}_run
           COMMAND ${name} -runs=100000 -max_len=4096 -seed=1 ${work} ${A_CORPUS})
  set_tests_properties(${name}_run PROPERTIES LABELS fuzz TIMEOUT 900)
endfunction()

# Adds every immediate subdirectory of the current source directory that has a CMakeLists.txt,
# in sorted order, so that a new stage needs no edit of its parent.
macro(imp_add_subdirectories)
  file(GLOB _imp_children LIST_DIRECTORIES true RELATIVE ${CMAKE_CURRENT_SOURCE_DIR}
       ${CMAKE_CURRENT_SOURCE_DIR}/*)
  list(SORT _imp_children)
  foreach(_imp_child ${_imp_children})
    if(IS_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/${_imp_child}
       AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${_imp_child}/CMakeLists.txt)
      add_subdirectory(${_imp_child})
    endif()
  endforeach()
endmacro()
