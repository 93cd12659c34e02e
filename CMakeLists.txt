# imp — interactive mesh planning for robots working on deforming surfaces.
#
# Parts (DESIGN.md section 3): protocol/ (wire contracts), shared/ (code both sides compile),
# target/ (the controller), host/ (perception), tools/ (the `imp` command, simulator, evaluation),
# tests/ (mirrors the tree). IMP_TARGET_ONLY builds protocol/, shared/ and target/ alone, as a
# control board needs them: Eigen, Cyclone DDS and the kernel's CAN headers, nothing else.
cmake_minimum_required(VERSION 3.22)
project(imp VERSION 0.1.0 LANGUAGES C CXX)

option(IMP_TARGET_ONLY "Build only protocol/, shared/ and target/ (no OpenCV, PCL or MuJoCo)" OFF)
option(IMP_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(IMP_TSAN "Build with ThreadSanitizer" OFF)
option(IMP_WERROR "Treat warnings as errors on project code" ON)
option(IMP_BUILD_TESTS "Build the tests" ON)
option(IMP_BUILD_BENCHMARKS "Build the Google Benchmark targets" ON)
option(IMP_WITH_DDS "Build the Cyclone DDS adapters" ON)
option(IMP_FUZZ "Build the libFuzzer targets (requires clang)" OFF)
option(IMP_TEST_PCH "Test executables share a precompiled header of gtest and Eigen" ON)
option(IMP_GOLD "Link with gold (GCC), which links the ~200 executables faster than ld.bfd" ON)
option(IMP_LIB_PCH "Libraries share a precompiled header of Eigen and std headers" ON)

if(IMP_SANITIZE AND IMP_TSAN)
  message(FATAL_ERROR "IMP_SANITIZE and IMP_TSAN cannot be combined")
endif()

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
endif()
# Keep assertions in RelWithDebInfo: the tests rely on them and the real-time path has none.
string(REPLACE "-DNDEBUG" "" CMAKE_CXX_FLAGS_RELWITHDEBINFO "${CMAKE_CXX_FLAGS_RELWITHDEBINFO}")

list(APPEND CMAKE_MODULE_PATH "${PROJECT_SOURCE_DIR}/tools/cmake")
include(ImpHelpers)

if(IMP_GOLD AND CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  include(CheckLinkerFlag)
  check_linker_flag(CXX -fuse-ld=gold IMP_HAVE_GOLD)
  if(IMP_HAVE_GOLD)
    add_link_options(-fuse-ld=gold)
  endif()
endif()

if(IMP_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=undefined
                      -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()
if(IMP_TSAN)
  add_compile_options(-fsanitize=thread -fno-omit-frame-pointer)
  add_link_options(-fsanitize=thread)
endif()

# ---- dependencies ---------------------------------------------------------------------------
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(Threads REQUIRED)
find_package(tinyxml2 REQUIRED)
find_path(IMP_TOMLPP_INCLUDE toml++/toml.h REQUIRED)
if(IMP_WITH_DDS)
  find_package(CycloneDDS REQUIRED)
endif()
if(NOT IMP_TARGET_ONLY)
  find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs)
  find_package(PCL 1.10 REQUIRED COMPONENTS common filters kdtree search)
  find_package(mujoco REQUIRED)
endif()
if(IMP_BUILD_TESTS)
  find_package(GTest REQUIRED)
  enable_testing()
endif()
if(IMP_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
endif()

# ---- the parts --------------------------------------------------------------------------------
add_subdirectory(protocol)
add_subdirectory(shared)
add_subdirectory(target)
if(NOT IMP_TARGET_ONLY)
  add_subdirectory(host)
  add_subdirectory(tools)
endif()
if(IMP_BUILD_TESTS)
  add_subdirectory(tests)
endif()
