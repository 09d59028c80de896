# SPDX-License-Identifier: Apache-2.0
# The library, one list per layer in layer order (docs/architecture.md): a file of a layer
# includes headers of its own layer and of the layers before it only (tests/structure_test.py).

# The seed's Table 1/2 design is shipped as data/zhu2018_table1.yaml and embedded in the
# library from that one file, so the built-in default and the shipped file cannot drift.
file(READ ${PROJECT_SOURCE_DIR}/data/zhu2018_table1.yaml P4PCAL_SEED_DESIGN_YAML)
configure_file(formats/seed_design.cc.in ${PROJECT_BINARY_DIR}/generated/seed_design.cc @ONLY)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/data/zhu2018_table1.yaml)
configure_file(base/version.cc.in ${PROJECT_BINARY_DIR}/generated/version.cc @ONLY)

# Status, files, attitude, camera models, targets, poses, the projection core, the thread loop.
set(P4PCAL_BASE_SOURCES
  base/attitude.cc
  base/lens_models.cc
  base/splined_model.cc
  base/camera.cc
  base/io.cc
  base/signals.cc
  base/shard.cc
  base/run_control.cc
  base/option_fields.cc
  base/pose.cc
  base/projection.cc
  base/target.cc
  base/coded_target.cc
  base/statistics.cc
  ${PROJECT_BINARY_DIR}/generated/version.cc)
# Closed form -> refinement -> sensitivity -> covariance -> EstimatePose.
set(P4PCAL_ESTIMATORS_SOURCES
  estimators/closed_form.cc
  estimators/closed_form_frame.cc
  estimators/levenberg_marquardt.cc
  estimators/refine.cc
  estimators/sensitivity.cc
  estimators/covariance.cc
  estimators/estimator_names.cc
  estimators/pose_requirement.cc
  estimators/estimator.cc)
# Image decoding, detection per target family, render, the pose of an image.
set(P4PCAL_VISION_SOURCES
  vision/png_gray.cc
  vision/detect.cc
  vision/detect_blobs.cc
  vision/detect_chessboard.cc
  vision/detect_coded.cc
  vision/coded_markers.cc
  vision/marker_decode.cc
  vision/marker_edges.cc
  vision/marker_geometry.cc
  vision/coded_pattern.cc
  vision/detect_circles.cc
  vision/detect_square.cc
  vision/detect_files.cc
  vision/render.cc
  vision/image_pose.cc)
# Intrinsic calibration in its parts.
set(P4PCAL_CALIBRATION_SOURCES
  calibration/views.cc
  calibration/start.cc
  calibration/solve.cc
  calibration/point_groups.cc
  calibration/normal_equations.cc
  calibration/outliers.cc
  calibration/projection_uncertainty.cc
  calibration/residual_tests.cc
  calibration/calibrate.cc
  calibration/calibration.cc
  calibration/splined_fit.cc
  calibration/next_view.cc
  calibration/next_view_objective.cc
  calibration/next_view_search.cc
  calibration/calibration_record.cc
  calibration/rig.cc
  calibration/rig_solve.cc
  calibration/rig_start.cc)
# The first-order budget, designs, Monte Carlo, target comparison.
set(P4PCAL_ANALYSIS_SOURCES
  analysis/budget.cc
  analysis/rig_budget.cc
  analysis/design.cc
  analysis/design_search.cc
  analysis/simulate.cc
  analysis/visibility.cc
  analysis/triangulate.cc
  analysis/rig_verdict.cc
  analysis/rig_diff.cc
  analysis/target_comparison.cc
  analysis/projection_diff.cc
  analysis/model_choice.cc
  analysis/cross_validation.cc
  analysis/judged_calibration.cc
  analysis/verdict.cc
  analysis/verdict_uncertainty.cc
  analysis/verdict_views.cc)
# Every reader and writer: YAML, camera files, corners files, CSV, SVG, Markdown.
set(P4PCAL_FORMATS_SOURCES
  formats/table.cc
  formats/yaml_sections.cc
  formats/svg_plot.cc
  formats/calibration_figures.cc
  formats/spline_figure.cc
  formats/board_poses_figure.cc
  formats/projection_diff_report.cc
  formats/target_spec.cc
  formats/design_file.cc
  ${PROJECT_BINARY_DIR}/generated/seed_design.cc
  formats/camera_file.cc
  formats/rig_file.cc
  formats/rig_views.cc
  formats/triangulation_report.cc
  formats/opencv_storage.cc
  formats/opencv_intrinsics.cc
  formats/basalt_calibration.cc
  formats/kalibr_camchain.cc
  formats/mrcal_cameramodel.cc
  formats/ros_camera_info.cc
  formats/corners_file.cc
  formats/calibration_views.cc
  formats/calibration_report.cc
  formats/budget_report.cc
  formats/rig_budget_report.cc
  formats/rig_report.cc
  formats/rig_diff_report.cc
  formats/pose_report.cc
  formats/next_view_report.cc
  formats/simulation_report.cc
  formats/target_comparison_report.cc
  formats/render_truth.cc)

# One object library per layer, compiled once; `p4pcal`, the static library consumers link
# (p4pcal::p4pcal, -lp4pcal), holds them all.
set(P4PCAL_LAYERS base estimators vision calibration analysis formats)
# Eigen and OpenCV's core are in the public headers (detect.h and render.h take cv::Mat); Ceres,
# yaml-cpp, the other OpenCV modules and the image decoders only in src/.
set(P4PCAL_PRIVATE_LIBS Ceres::ceres yaml-cpp ${OpenCV_LIBS} Threads::Threads JPEG::JPEG PNG::PNG Libdeflate::Libdeflate)
function(p4pcal_library_settings target)
  target_compile_features(${target} PUBLIC cxx_std_17)
  target_include_directories(${target}
    PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>
    PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})  # private headers as "<layer>/name.h"
  target_link_libraries(${target} PUBLIC Eigen3::Eigen opencv_core PRIVATE ${P4PCAL_PRIVATE_LIBS})
  # OpenCV 4.6's imported targets carry no include directories.
  target_include_directories(${target} PUBLIC $<BUILD_INTERFACE:${OpenCV_INCLUDE_DIRS}>)
  target_compile_options(${target} PRIVATE ${P4PCAL_WARNINGS})
  set_target_properties(${target} PROPERTIES POSITION_INDEPENDENT_CODE ON)
endfunction()

set(P4PCAL_OBJECTS "")
foreach(layer IN LISTS P4PCAL_LAYERS)
  string(TOUPPER ${layer} upper)
  add_library(p4pcal_${layer} OBJECT ${P4PCAL_${upper}_SOURCES})
  p4pcal_library_settings(p4pcal_${layer})
  list(APPEND P4PCAL_OBJECTS $<TARGET_OBJECTS:p4pcal_${layer}>)
  # The linker's check of the layer order (docs/architecture.md): the layer's objects with those
  # of the layers before it, linked as a shared library that may leave no symbol undefined, so
  # that a call into a later layer fails the build. (Not under the sanitizers, whose runtime is
  # the executable's.)
  if(NOT (P4PCAL_SANITIZE OR P4PCAL_FUZZ OR P4PCAL_TSAN))
    add_library(p4pcal_${layer}_layer_check SHARED ${P4PCAL_OBJECTS})
    target_link_libraries(p4pcal_${layer}_layer_check PRIVATE ${P4PCAL_PRIVATE_LIBS} Eigen3::Eigen opencv_core)
    target_link_options(p4pcal_${layer}_layer_check PRIVATE -Wl,--no-undefined)
  endif()
endforeach()

add_library(p4pcal STATIC ${P4PCAL_OBJECTS})
add_library(p4pcal::p4pcal ALIAS p4pcal)
p4pcal_library_settings(p4pcal)
