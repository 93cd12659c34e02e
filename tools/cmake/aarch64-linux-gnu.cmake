# Cross toolchain for a 64-bit ARM control board (Raspberry Pi 4/5 class) with Debian's
# cross compilers (crossbuild-essential-arm64) and multi-arch arm64 -dev packages
# (tools/install-deps --cross). Tests run under qemu-aarch64 through CMAKE_CROSSCOMPILING_EMULATOR.
#
#   cmake -S . -B build/arm64 -G Ninja -DCMAKE_TOOLCHAIN_FILE=tools/cmake/aarch64-linux-gnu.cmake \
#         -DIMP_TARGET_ONLY=ON
set(CMAKE_SYSTEM_NAME Linux)
set(CMAKE_SYSTEM_PROCESSOR aarch64)
set(CMAKE_LIBRARY_ARCHITECTURE aarch64-linux-gnu)

set(CMAKE_C_COMPILER aarch64-linux-gnu-gcc)
set(CMAKE_CXX_COMPILER aarch64-linux-gnu-g++)
# GCC contracts a*b+c into fused multiply-adds on aarch64 by default (x86-64 without -march has no
# FMA): keep the arithmetic of both builds identical, so results agree to the last bit.
set(CMAKE_C_FLAGS_INIT "-ffp-contract=off")
set(CMAKE_CXX_FLAGS_INIT "-ffp-contract=off")

# Multi-arch: arm64 libraries are in /usr/lib/aarch64-linux-gnu, headers in /usr/include (shared
# with the build machine) and /usr/include/aarch64-linux-gnu. Search programs (idlc) on the build
# machine, libraries and packages for the target only.
set(CMAKE_FIND_ROOT_PATH /usr/aarch64-linux-gnu)
set(CMAKE_FIND_ROOT_PATH_MODE_PROGRAM NEVER)
set(CMAKE_FIND_ROOT_PATH_MODE_LIBRARY BOTH)
set(CMAKE_FIND_ROOT_PATH_MODE_INCLUDE BOTH)
set(CMAKE_FIND_ROOT_PATH_MODE_PACKAGE BOTH)
list(APPEND CMAKE_PREFIX_PATH /usr/lib/aarch64-linux-gnu/cmake)
set(ENV{PKG_CONFIG_LIBDIR} /usr/lib/aarch64-linux-gnu/pkgconfig:/usr/share/pkgconfig)

find_program(IMP_QEMU_AARCH64 qemu-aarch64)
if(IMP_QEMU_AARCH64)
  # -L: the arm64 dynamic loader and libraries of the multi-arch install.
  set(CMAKE_CROSSCOMPILING_EMULATOR ${IMP_QEMU_AARCH64} -L /usr/aarch64-linux-gnu)
endif()
