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

include(GNUInstallDirs)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(Ceres REQUIRED)
find_package(OpenCV REQUIRED COMPONENTS core imgproc features2d calib3d imgcodecs aruco)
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
  tools/cmd_simulate.cc
  tools/cmd_compare_targets.cc
  tools/cmd_diff.cc
  tools/cmd_pose.cc
  tools/cmd_render.cc
  tools/cmd_detect.cc
  tools/cmd_design.cc
  tools/cmd_next_view.cc
  tools/overlay.cc)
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

# Installation: headers, library, the p4pcal binary and a CMake package config.
install(DIRECTORY include/p4pcal DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(TARGETS p4pcal EXPORT p4pcalTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
  INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(TARGETS p4pcal_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(EXPORT p4pcalTargets NAMESPACE p4pcal::
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/p4pcal)
include(CMakePackageConfigHelpers)
configure_package_config_file(cmake/p4pcalConfig.cmake.in
  ${PROJECT_BINARY_DIR}/p4pcalConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/p4pcal)
write_basic_package_version_file(${PROJECT_BINARY_DIR}/p4pcalConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/p4pcalConfig.cmake
              ${PROJECT_BINARY_DIR}/p4pcalConfigVersion.cmake
              cmake/FindLibdeflate.cmake
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/p4pcal)
install(FILES data/zhu2018_table1.yaml DESTINATION ${CMAKE_INSTALL_DATADIR}/p4pcal)

# pkg-config beside the CMake package, for Makefile users: relocatable (its prefix is found from
# its own directory), so the same file serves `cmake --install --prefix` and the Debian package.
file(RELATIVE_PATH P4PCAL_PC_PREFIX_FROM_PCFILEDIR /prefix/${CMAKE_INSTALL_LIBDIR}/pkgconfig /prefix)
configure_file(cmake/p4pcal.pc.in ${PROJECT_BINARY_DIR}/p4pcal.pc @ONLY)
install(FILES ${PROJECT_BINARY_DIR}/p4pcal.pc DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig)

# bash completion, read from the tool itself (tools/shell/p4pcal.bash).
install(FILES tools/shell/p4pcal.bash DESTINATION ${CMAKE_INSTALL_DATADIR}/bash-completion/completions
        RENAME p4pcal)

# Man pages from the --help texts (help2man), at build time: p4pcal(1) and p4pcal-<command>(1).
find_program(HELP2MAN help2man)
if(HELP2MAN)
  add_custom_command(OUTPUT ${PROJECT_BINARY_DIR}/man/p4pcal.1
    COMMAND ${CMAKE_COMMAND} -DTOOL=$<TARGET_FILE:p4pcal_cli> -DHELP2MAN=${HELP2MAN}
            -DOUTPUT_DIR=${PROJECT_BINARY_DIR}/man -P ${PROJECT_SOURCE_DIR}/cmake/man_pages.cmake
    DEPENDS p4pcal_cli ${PROJECT_SOURCE_DIR}/cmake/man_pages.cmake
    COMMENT "Man pages from p4pcal --help (help2man)")
  add_custom_target(p4pcal_man ALL DEPENDS ${PROJECT_BINARY_DIR}/man/p4pcal.1)
  install(DIRECTORY ${PROJECT_BINARY_DIR}/man/ DESTINATION ${CMAKE_INSTALL_MANDIR}/man1 FILES_MATCHING PATTERN "*.1")
else()
  message(STATUS "help2man not found: no man pages")
endif()

# `make package`: one Debian package with the tool, the library, the headers, the CMake and
# pkg-config packages, the Python module, the man pages and the completion. Runtime library
# dependencies come from dpkg-shlibdeps; the -dev packages are what the headers and the static
# library need to be used.
set(CPACK_GENERATOR DEB)
set(CPACK_PACKAGE_NAME p4pcal)
set(CPACK_PACKAGE_VERSION ${PROJECT_VERSION})
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY ${PROJECT_DESCRIPTION})
set(CPACK_PACKAGE_CONTACT "p4pcal developers <p4pcal@users.noreply.github.com>")
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_SECTION science)
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
set(CPACK_DEBIAN_PACKAGE_DEPENDS
    "python3, python3-numpy, libceres-dev, libeigen3-dev, libopencv-dev, libyaml-cpp-dev, libjpeg-dev, libpng-dev, libdeflate-dev")
set(CPACK_DEBIAN_PACKAGE_SUGGESTS "python3-opencv, python3-pandas")
include(CPack)
