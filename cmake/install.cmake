# SPDX-License-Identifier: Apache-2.0
# Installation, in two components that CPack makes two Debian packages of:
#   runtime -> p4pcal: the tool, the Python package, man pages, bash completion, the docs
#              (/usr/share/doc/p4pcal) and the example sets (/usr/share/p4pcal/data), depending on
#              runtime libraries only (dpkg-shlibdeps);
#   dev     -> libp4pcal-dev: headers, the static library, the CMake package and p4pcal.pc,
#              depending on the -dev packages the headers and the library's link need, and on p4pcal.
# A plain `cmake --install` installs both.
include(GNUInstallDirs)
set(P4PCAL_DOC_DIR ${CMAKE_INSTALL_DATADIR}/doc/p4pcal)

# ---- dev ----------------------------------------------------------------------------------------
install(DIRECTORY include/p4pcal DESTINATION ${CMAKE_INSTALL_INCLUDEDIR} COMPONENT dev)
install(TARGETS p4pcal EXPORT p4pcalTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} COMPONENT dev
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR} COMPONENT dev
  INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(EXPORT p4pcalTargets NAMESPACE p4pcal:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/p4pcal COMPONENT dev)
include(CMakePackageConfigHelpers)
configure_package_config_file(cmake/p4pcalConfig.cmake.in
  ${PROJECT_BINARY_DIR}/p4pcalConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/p4pcal)
write_basic_package_version_file(${PROJECT_BINARY_DIR}/p4pcalConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/p4pcalConfig.cmake
              ${PROJECT_BINARY_DIR}/p4pcalConfigVersion.cmake
              cmake/FindLibdeflate.cmake
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/p4pcal COMPONENT dev)
# pkg-config beside the CMake package, for Makefile users: relocatable (its prefix is found from
# its own directory), so the same file serves `cmake --install --prefix` and the Debian package.
# The OpenCV modules p4pcal links are named one by one (opencv4.pc would bring all of OpenCV).
file(RELATIVE_PATH P4PCAL_PC_PREFIX_FROM_PCFILEDIR /prefix/${CMAKE_INSTALL_LIBDIR}/pkgconfig /prefix)
set(P4PCAL_PC_OPENCV_LIBS "")
foreach(module ${P4PCAL_OPENCV_MODULES})
  string(APPEND P4PCAL_PC_OPENCV_LIBS " -lopencv_${module}")
endforeach()
string(REPLACE ";" " -I" P4PCAL_PC_OPENCV_CFLAGS "-I${OpenCV_INCLUDE_DIRS}")
configure_file(cmake/p4pcal.pc.in ${PROJECT_BINARY_DIR}/p4pcal.pc @ONLY)
install(FILES ${PROJECT_BINARY_DIR}/p4pcal.pc DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig COMPONENT dev)

# ---- runtime -------------------------------------------------------------------------------------
install(TARGETS p4pcal_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR} COMPONENT runtime)
install(FILES data/zhu2018_table1.yaml DESTINATION ${CMAKE_INSTALL_DATADIR}/p4pcal COMPONENT runtime)
# The sets the README's examples use, under /usr/share/p4pcal/data (README: "From the package").
# The fisheye and circle-grid sets are not shipped: their sources state no licence (cmake/debian/copyright).
install(DIRECTORY data/opencv-chessboard-9x6-left data/charuco-5x7-tutorial data/seed-square-table4
        DESTINATION ${CMAKE_INSTALL_DATADIR}/p4pcal/data COMPONENT runtime)
install(FILES data/beyond_four_points.yaml DESTINATION ${CMAKE_INSTALL_DATADIR}/p4pcal/data COMPONENT runtime)
# bash completion, read from the tool itself (tools/shell/p4pcal.bash).
install(FILES tools/shell/p4pcal.bash DESTINATION ${CMAKE_INSTALL_DATADIR}/bash-completion/completions
        RENAME p4pcal COMPONENT runtime)

# The docs, with Debian's copyright and the changelog gzipped (-9n: reproducible), in both
# packages' doc directories (Debian policy 12.5 and 12.7).
# changelog.gz is Debian's format (a native package's, policy 12.7): one entry for this version
# pointing to CHANGELOG.md, which is installed beside it. Its date is SOURCE_DATE_EPOCH's when set.
string(TIMESTAMP P4PCAL_CHANGELOG_DATE "%a, %d %b %Y %H:%M:%S +0000" UTC)
configure_file(cmake/debian/changelog.in ${PROJECT_BINARY_DIR}/doc/changelog @ONLY)
add_custom_command(OUTPUT ${PROJECT_BINARY_DIR}/doc/changelog.gz
  COMMAND gzip -9nc ${PROJECT_BINARY_DIR}/doc/changelog > ${PROJECT_BINARY_DIR}/doc/changelog.gz
  DEPENDS ${PROJECT_BINARY_DIR}/doc/changelog
  COMMENT "changelog.gz for the packages")
add_custom_target(p4pcal_changelog ALL DEPENDS ${PROJECT_BINARY_DIR}/doc/changelog.gz)
install(FILES README.md CHANGELOG.md cmake/debian/copyright ${PROJECT_BINARY_DIR}/doc/changelog.gz
        DESTINATION ${P4PCAL_DOC_DIR} COMPONENT runtime)
install(DIRECTORY docs/ DESTINATION ${P4PCAL_DOC_DIR}/docs COMPONENT runtime)
install(FILES cmake/debian/copyright ${PROJECT_BINARY_DIR}/doc/changelog.gz
        DESTINATION ${CMAKE_INSTALL_DATADIR}/doc/libp4pcal-dev COMPONENT dev)

# Man pages from the --help texts (help2man), gzipped, at build time: p4pcal(1) and p4pcal-<command>(1).
find_program(HELP2MAN help2man)
if(HELP2MAN)
  add_custom_command(OUTPUT ${PROJECT_BINARY_DIR}/man/p4pcal.1.gz
    COMMAND ${CMAKE_COMMAND} -DTOOL=$<TARGET_FILE:p4pcal_cli> -DHELP2MAN=${HELP2MAN}
            -DOUTPUT_DIR=${PROJECT_BINARY_DIR}/man -DDOC_DIR=/usr/${P4PCAL_DOC_DIR}
            -P ${PROJECT_SOURCE_DIR}/cmake/man_pages.cmake
    DEPENDS p4pcal_cli ${PROJECT_SOURCE_DIR}/cmake/man_pages.cmake
    COMMENT "Man pages from p4pcal --help (help2man)")
  add_custom_target(p4pcal_man ALL DEPENDS ${PROJECT_BINARY_DIR}/man/p4pcal.1.gz)
  install(DIRECTORY ${PROJECT_BINARY_DIR}/man/ DESTINATION ${CMAKE_INSTALL_MANDIR}/man1 COMPONENT runtime
          FILES_MATCHING PATTERN "*.1.gz")
else()
  message(STATUS "help2man not found: no man pages")
endif()

# ---- the packages (`make package`, cpack -G DEB) -------------------------------------------------
set(CPACK_GENERATOR DEB)
set(CPACK_PACKAGE_NAME p4pcal)
set(CPACK_PACKAGE_VERSION ${PROJECT_VERSION})
set(CPACK_PACKAGE_CONTACT "p4pcal developers <p4pcal@users.noreply.github.com>")
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
set(CPACK_STRIP_FILES ON)  # the tool and the Python module (a static library is never stripped)
set(CPACK_DEB_COMPONENT_INSTALL ON)
set(CPACK_COMPONENTS_ALL runtime dev)
set(CPACK_DEBIAN_RUNTIME_PACKAGE_NAME p4pcal)
set(CPACK_DEBIAN_DEV_PACKAGE_NAME libp4pcal-dev)
set(CPACK_DEBIAN_RUNTIME_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_DEV_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_RUNTIME_PACKAGE_SECTION science)
set(CPACK_DEBIAN_DEV_PACKAGE_SECTION libdevel)
# Runtime libraries from dpkg-shlibdeps on the tool and the module (they link libp4pcal
# statically), BLAS and LAPACK by their virtual names (cmake/runtime_depends.cmake.in).
set(CPACK_DEBIAN_RUNTIME_PACKAGE_SHLIBDEPS OFF)
if(P4PCAL_PYTHON_DEPENDS)  # python/CMakeLists.txt: the module's CPython version
  set(P4PCAL_RUNTIME_DEPENDS "${P4PCAL_PYTHON_DEPENDS}, python3-numpy")
else()
  set(P4PCAL_RUNTIME_DEPENDS "python3, python3-numpy")
endif()
set(P4PCAL_RUNTIME_BINARIES $<TARGET_FILE:p4pcal_cli>)
if(TARGET p4pcal_python)
  list(APPEND P4PCAL_RUNTIME_BINARIES $<TARGET_FILE:p4pcal_python>)
endif()
configure_file(cmake/runtime_depends.cmake.in ${PROJECT_BINARY_DIR}/runtime_depends.cmake.in @ONLY)
file(GENERATE OUTPUT ${PROJECT_BINARY_DIR}/runtime_depends.cmake INPUT ${PROJECT_BINARY_DIR}/runtime_depends.cmake.in)
set(CPACK_PROJECT_CONFIG_FILE ${PROJECT_BINARY_DIR}/runtime_depends.cmake)
set(CPACK_DEBIAN_RUNTIME_PACKAGE_SUGGESTS "python3-opencv, python3-pandas, python3-dask, python3-distributed")
# The headers include Eigen and OpenCV's core; the static library links Ceres, glog, yaml-cpp,
# libjpeg, libpng, libdeflate and the OpenCV modules of P4PCAL_OPENCV_MODULES; the CMake package
# finds OpenCV through libopencv-dev's OpenCVConfig.cmake.
set(CPACK_DEBIAN_DEV_PACKAGE_DEPENDS
    "p4pcal (= ${PROJECT_VERSION}), libeigen3-dev, libceres-dev, libgoogle-glog-dev, libopencv-dev, libyaml-cpp-dev, libjpeg-dev, libpng-dev, libdeflate-dev")
# The synopsis (CPack puts the summary first in each package) and the extended descriptions,
# lines within 80 columns (lintian).
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "camera attitude and intrinsic calibration with uncertainty")
set(CPACK_DEBIAN_RUNTIME_DESCRIPTION "p4pcal calibrates a camera (its intrinsics, and its attitude against a
planar target) and says how precise each result is: a closed-form P4P for
coplanar points refined over checkerboards, circle grids, ChArUco and
AprilGrid boards, intrinsic calibration with its covariance and a verdict,
first-order error budgets and Monte Carlo of a rig design.
.
This package holds the p4pcal command-line tool, the Python module, man
pages, bash completion, the documentation and example image sets.")
set(CPACK_DEBIAN_DEV_DESCRIPTION "Development files: the C++17 library behind p4pcal, its headers,
the static library, the CMake package (find_package(p4pcal), target
p4pcal::p4pcal) and a pkg-config file (p4pcal.pc).")
include(CPack)
