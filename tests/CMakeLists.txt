# SPDX-License-Identifier: Apache-2.0
find_package(GTest REQUIRED)
include(GoogleTest)

set(P4PCAL_TESTS
  attitude_test
  budget_test
  calibrate_test
  camera_test
  camera_file_test
  closed_form_test
  covariance_test
  estimator_test
  refine_test
  reliability_test
  render_detect_test
  design_test
  detect_real_test
  image_pose_test
  io_test
  hostile_input_test
  png_test
  seed_reproduction_test
  simulate_test
  target_test
  cli_test
  cli_more_test
  cli_calibrate_test
  cli_reliability_test
  cli_hostile_test
  cli_shell_test
  verdict_test
  cli_verdict_test
  projection_diff_test
  coded_target_test
  coded_render_test
  calibrate_coded_test
  cli_detect_test
  visibility_test
  lens_models_test
  fisheye_camera_test
  fisheye_calibrate_test
  cli_fisheye_test
  design_search_test
  next_view_test
  next_view_search_test
  cli_next_view_test
  next_view_replay_test
  cli_papercuts_test
  cancel_test
  fisheye_aprilgrid_test
  model_choice_test
  splined_model_test
  splined_calibrate_test
  splined_real_test)
foreach(name ${P4PCAL_TESTS})
  add_executable(${name} ${name}.cc)
  # Ceres directly: tests compare with ceres::Covariance and Ceres' rotations (p4pcal links it privately).
  target_link_libraries(${name} PRIVATE p4pcal Ceres::ceres GTest::gtest GTest::gtest_main ${OpenCV_LIBS})
  target_include_directories(${name} PRIVATE ${OpenCV_INCLUDE_DIRS} ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_options(${name} PRIVATE ${P4PCAL_WARNINGS})
  target_compile_definitions(${name} PRIVATE
    P4PCAL_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    P4PCAL_BINARY="$<TARGET_FILE:p4pcal_cli>")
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
add_dependencies(cli_test p4pcal_cli)
add_dependencies(cli_more_test p4pcal_cli)
add_dependencies(cli_calibrate_test p4pcal_cli)
target_link_libraries(cli_calibrate_test PRIVATE yaml-cpp)
target_link_libraries(cli_test PRIVATE yaml-cpp)
target_link_libraries(cli_fisheye_test PRIVATE yaml-cpp)
add_dependencies(cli_reliability_test p4pcal_cli)
add_dependencies(cli_hostile_test p4pcal_cli)
target_link_libraries(cli_reliability_test PRIVATE yaml-cpp JPEG::JPEG)
add_dependencies(cli_verdict_test p4pcal_cli)
add_dependencies(cli_detect_test p4pcal_cli)
add_dependencies(cli_fisheye_test p4pcal_cli)
add_dependencies(design_search_test p4pcal_cli)
add_dependencies(cli_next_view_test p4pcal_cli)
target_link_libraries(cli_verdict_test PRIVATE yaml-cpp)

# The source tree's rules (layers, includes, file and function lengths: docs/architecture.md),
# and a self-test that they catch violations planted for it.
find_package(Python3 REQUIRED COMPONENTS Interpreter)
add_test(NAME structure COMMAND Python3::Interpreter ${CMAKE_CURRENT_SOURCE_DIR}/structure_test.py ${PROJECT_SOURCE_DIR})
# The calibration report in a real browser (headless Chromium through Selenium, Debian's
# chromium, chromium-driver and python3-selenium for Debian's interpreter: scripts/install-deps.sh).
set(P4PCAL_BROWSER_PYTHON /usr/bin/python3)
add_test(NAME report_browser COMMAND ${P4PCAL_BROWSER_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/report_browser_test.py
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
add_dependencies(cli_shell_test p4pcal_cli)
add_dependencies(cli_papercuts_test p4pcal_cli)
