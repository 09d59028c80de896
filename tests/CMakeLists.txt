# SPDX-License-Identifier: Apache-2.0
find_package(GTest REQUIRED)
include(GoogleTest)

# One folder per layer of the library (docs/architecture.md), each test named by the concept it
# proves, and cli/ for the tool as users meet it (python/ holds the binding's, python/CMakeLists.txt
# runs them). A test's executable is its file's name; cli/'s are prefixed cli_ (cli_calibrate_test).
set(P4PCAL_TESTS
  base/attitude_test
  base/camera_test
  base/lens_models_test
  base/splined_model_test
  base/io_test
  base/target_test
  base/run_control_test
  estimators/closed_form_test
  estimators/refine_test
  estimators/covariance_test
  estimators/estimator_test
  estimators/fisheye_camera_test
  vision/png_test
  vision/render_detect_test
  vision/detect_real_test
  vision/coded_target_test
  vision/coded_render_test
  vision/image_pose_test
  vision/fisheye_aprilgrid_test
  calibration/calibrate_test
  calibration/calibrate_coded_test
  calibration/fisheye_calibrate_test
  calibration/splined_calibrate_test
  calibration/splined_real_test
  calibration/next_view_test
  calibration/next_view_search_test
  calibration/next_view_replay_test
  calibration/rig_test
  analysis/budget_test
  analysis/seed_reproduction_test
  analysis/design_test
  analysis/design_search_test
  analysis/simulate_test
  analysis/verdict_test
  analysis/projection_diff_test
  analysis/visibility_test
  analysis/triangulate_test
  analysis/rig_verdict_test
  analysis/rig_diff_test
  analysis/rig_budget_test
  analysis/model_choice_test
  formats/camera_file_test
  formats/table_test
  formats/bad_input_test
  formats/limits_test
  formats/rig_exports_test
  cli/basics_test
  cli/calibrate_test
  cli/compare_targets_test
  cli/detect_test
  cli/fisheye_test
  cli/next_view_test
  cli/pose_test
  cli/simulate_test
  cli/verdict_test
  cli/shell_test
  cli/bad_input_test
  cli/limits_test
  cli/flags_test
  cli/rig_test)
foreach(source ${P4PCAL_TESTS})
  get_filename_component(folder ${source} DIRECTORY)
  get_filename_component(name ${source} NAME)
  if(folder STREQUAL "cli")
    set(name cli_${name})
  endif()
  add_executable(${name} ${source}.cc)
  # Ceres directly: tests compare with ceres::Covariance and Ceres' rotations (p4pcal links it privately).
  target_link_libraries(${name} PRIVATE p4pcal Ceres::ceres GTest::gtest GTest::gtest_main ${OpenCV_LIBS})
  target_include_directories(${name} PRIVATE ${OpenCV_INCLUDE_DIRS} ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_options(${name} PRIVATE ${P4PCAL_WARNINGS})
  target_compile_definitions(${name} PRIVATE
    P4PCAL_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    P4PCAL_BINARY="$<TARGET_FILE:p4pcal_cli>")
  # The command-line tests run the tool.
  if(folder STREQUAL "cli")
    add_dependencies(${name} p4pcal_cli)
  endif()
  # image_pose_test decodes non-images through OpenCV's imgcodecs, which leaves a dynamic TLS block
  # of libgdal behind; since the aruco module is linked too, LeakSanitizer's tracer crashes on it at
  # process exit ("Tracer caught signal 11" after every test passed). Its leak check is off for that
  # binary alone under the sanitizers; ASan's and UBSan's other checks stay on.
  set(properties "")
  if(P4PCAL_SANITIZE AND name STREQUAL "image_pose_test")
    set(properties PROPERTIES ENVIRONMENT "ASAN_OPTIONS=detect_leaks=0")
  endif()
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 ${properties})
endforeach()
target_link_libraries(png_test PRIVATE PNG::PNG)
target_link_libraries(cli_calibrate_test PRIVATE yaml-cpp)
target_link_libraries(cli_basics_test PRIVATE yaml-cpp)
target_link_libraries(cli_fisheye_test PRIVATE yaml-cpp)
target_link_libraries(cli_rig_test PRIVATE yaml-cpp)
target_link_libraries(rig_exports_test PRIVATE yaml-cpp)
target_link_libraries(cli_limits_test PRIVATE yaml-cpp JPEG::JPEG)
add_dependencies(design_search_test p4pcal_cli)
target_link_libraries(cli_verdict_test PRIVATE yaml-cpp)

# The source tree's rules (layers, includes, file and function lengths: docs/architecture.md),
# and a self-test that they catch violations planted for it.
find_package(Python3 REQUIRED COMPONENTS Interpreter)
add_test(NAME structure COMMAND Python3::Interpreter ${CMAKE_CURRENT_SOURCE_DIR}/structure_test.py ${PROJECT_SOURCE_DIR})
# The calibration report in a real browser (headless Chromium through Selenium, Debian's
# chromium, chromium-driver and python3-selenium for Debian's interpreter: scripts/install-deps.sh).
set(P4PCAL_BROWSER_PYTHON /usr/bin/python3)
add_test(NAME report_browser COMMAND ${P4PCAL_BROWSER_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/formats/report_browser_test.py
         $<TARGET_FILE:p4pcal_cli> ${PROJECT_SOURCE_DIR})
set_tests_properties(report_browser PROPERTIES TIMEOUT 300)
add_test(NAME structure_self_test COMMAND Python3::Interpreter ${CMAKE_CURRENT_SOURCE_DIR}/structure_test.py --self-test)

# Installs into a temporary prefix (and, in a plain build, packages and unpacks the .deb), then
# builds a consumer project against it with CMake and with pkg-config (install_consumer/run.cmake).
set(P4PCAL_CONSUMER_MODES install)
find_program(P4PCAL_DPKG_DEB dpkg-deb)
find_program(P4PCAL_LINTIAN lintian)  # the packages' check (scripts/install-deps.sh installs it)
if(P4PCAL_DPKG_DEB AND NOT P4PCAL_SANITIZE)
  list(APPEND P4PCAL_CONSUMER_MODES package)
endif()
foreach(mode ${P4PCAL_CONSUMER_MODES})
  add_test(NAME ${mode}_consumer
    COMMAND ${CMAKE_COMMAND}
      -DMODE=${mode} -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DBINARY_DIR=${PROJECT_BINARY_DIR}
      -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/${mode}_consumer
      -DGENERATOR=${CMAKE_GENERATOR} -DVERSION=${PROJECT_VERSION} -DCXX=${CMAKE_CXX_COMPILER} -DLIBDIR=${CMAKE_INSTALL_LIBDIR}
      -DCPACK=${CMAKE_CPACK_COMMAND} "-DLINTIAN=$<$<BOOL:${P4PCAL_LINTIAN}>:${P4PCAL_LINTIAN}>" "-DPYTHON=$<$<TARGET_EXISTS:p4pcal_python>:${P4PCAL_PYTHON_INTERPRETER}>"
      "-DCONSUMER_LINK_FLAGS=$<$<BOOL:${P4PCAL_SANITIZE}>:-fsanitize=address,undefined>"
      -P ${CMAKE_CURRENT_SOURCE_DIR}/install_consumer/run.cmake)
  set_tests_properties(${mode}_consumer PROPERTIES TIMEOUT 900)
endforeach()
