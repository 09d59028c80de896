# SPDX-License-Identifier: Apache-2.0
cmake_minimum_required(VERSION 3.20)
# The one version number: the library (p4pcal::Version(), version.h), `p4pcal --version`, the
# Python module's __version__, the CMake and pkg-config packages and the Debian package.
project(p4pcal VERSION 0.5.0 LANGUAGES CXX
        DESCRIPTION "Camera attitude and intrinsic calibration from planar targets, with honest uncertainty")

# C++17 is a usage requirement of the library (target_compile_features in src/), so everything
# that links it, here or in a consumer's project, compiles as C++17.
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(P4PCAL_BUILD_TESTS "Build the GoogleTest suite" ON)
option(P4PCAL_BUILD_BENCH "Build the Google Benchmark binaries" ON)
option(P4PCAL_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(P4PCAL_TSAN "Build with ThreadSanitizer (the threaded tests: make tsan)" OFF)
option(P4PCAL_FUZZ "Build the libFuzzer targets of tests/fuzz (clang; ASan and UBSan)" OFF)
option(P4PCAL_PYTHON "Build the Python module (python/, pybind11) when pybind11 is found" ON)

# Libraries, the CMake package and p4pcal.pc under Debian's multiarch directory
# (lib/x86_64-linux-gnu), whatever the prefix: GNUInstallDirs picks it for /usr alone, and the
# packages are made with a /usr/local build's paths. -DCMAKE_INSTALL_LIBDIR=lib keeps the old one.
if(NOT DEFINED CMAKE_INSTALL_LIBDIR AND CMAKE_LIBRARY_ARCHITECTURE)
  set(CMAKE_INSTALL_LIBDIR "lib/${CMAKE_LIBRARY_ARCHITECTURE}" CACHE PATH "object code libraries (lib/<multiarch>)")
endif()
include(GNUInstallDirs)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(Ceres REQUIRED)
# The OpenCV modules p4pcal uses (also what p4pcal.pc and the CMake package name).
set(P4PCAL_OPENCV_MODULES aruco calib3d features2d imgcodecs imgproc core)
find_package(OpenCV REQUIRED COMPONENTS ${P4PCAL_OPENCV_MODULES})
find_package(yaml-cpp REQUIRED)
find_package(Threads REQUIRED)
# libjpeg and libpng directly for JPEG and 8-bit PNG files: their warnings and errors become
# p4pcal's message instead of stderr text (OpenCV 4.6 leaves their default handlers in place).
find_package(JPEG REQUIRED)
find_package(PNG REQUIRED)
# libdeflate inflates 8-bit gray PNGs (src/vision/png_gray.cc): 7x zlib's inflate on large,
# highly compressible images, where decoding was most of `pose`. Debian's 1.14 has no CMake
# package: cmake/FindLibdeflate.cmake makes the imported target Libdeflate::Libdeflate (installed
# with p4pcal's package, which finds it again with find_dependency).
list(APPEND CMAKE_MODULE_PATH ${PROJECT_SOURCE_DIR}/cmake)
find_package(Libdeflate REQUIRED)

set(P4PCAL_WARNINGS -Wall -Wextra -Wpedantic)
# clang: UBSan is not applied inside Eigen's and Ceres' headers (tests/ubsan.ignorelist says why).
if((P4PCAL_SANITIZE OR P4PCAL_FUZZ) AND CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  add_compile_options(-fsanitize-ignorelist=${PROJECT_SOURCE_DIR}/tests/ubsan.ignorelist)
endif()
if(P4PCAL_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "P4PCAL_FUZZ needs clang (libFuzzer): configure with -DCMAKE_CXX_COMPILER=clang++")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()
if(P4PCAL_TSAN)
  add_compile_options(-fsanitize=thread -fno-omit-frame-pointer)
  add_link_options(-fsanitize=thread)
endif()
if(P4PCAL_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

add_subdirectory(src)  # the library, layer by layer (docs/architecture.md)

add_executable(p4pcal_cli
  tools/main.cc
  tools/cli.cc
  tools/calibration_input.cc
  tools/cmd_budget.cc
  tools/cmd_calibrate.cc
  tools/calibrate_rig.cc
  tools/cmd_triangulate.cc
  tools/cmd_simulate.cc
  tools/cmd_compare_targets.cc
  tools/cmd_diff.cc
  tools/cmd_pose.cc
  tools/cmd_render.cc
  tools/cmd_detect.cc
  tools/cmd_design.cc
  tools/cmd_next_view.cc
  tools/overlay.cc
  tools/terminal.cc)
set_target_properties(p4pcal_cli PROPERTIES OUTPUT_NAME p4pcal)
target_link_libraries(p4pcal_cli PRIVATE p4pcal ${OpenCV_LIBS})
target_compile_options(p4pcal_cli PRIVATE ${P4PCAL_WARNINGS})

if(P4PCAL_BUILD_TESTS)
  enable_testing()
endif()
if(P4PCAL_PYTHON)
  add_subdirectory(python)  # before tests/: the package test imports the module it builds
endif()
if(P4PCAL_BUILD_TESTS)
  add_subdirectory(tests)
endif()
if(P4PCAL_FUZZ)
  add_subdirectory(tests/fuzz)
endif()
if(P4PCAL_BUILD_BENCH)
  find_package(benchmark QUIET)
  if(benchmark_FOUND)
    add_subdirectory(bench)
  else()
    message(STATUS "Google Benchmark not found: bench/ is not built")
  endif()
endif()

# Installation and the two Debian packages (cmake/install.cmake): p4pcal (component runtime) and
# libp4pcal-dev (component dev).
include(cmake/install.cmake)
