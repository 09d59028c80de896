# SPDX-License-Identifier: Apache-2.0
add_executable(pose_bench pose_bench.cc)
target_link_libraries(pose_bench PRIVATE p4pcal benchmark::benchmark ${OpenCV_LIBS})
target_include_directories(pose_bench PRIVATE ${OpenCV_INCLUDE_DIRS})
target_compile_options(pose_bench PRIVATE ${P4PCAL_WARNINGS})

add_executable(detect_bench detect_bench.cc)
target_link_libraries(detect_bench PRIVATE p4pcal benchmark::benchmark ${OpenCV_LIBS})
target_include_directories(detect_bench PRIVATE ${OpenCV_INCLUDE_DIRS})
target_compile_options(detect_bench PRIVATE ${P4PCAL_WARNINGS})
target_compile_definitions(detect_bench PRIVATE P4PCAL_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

add_executable(calibrate_bench calibrate_bench.cc)
target_link_libraries(calibrate_bench PRIVATE p4pcal benchmark::benchmark ${OpenCV_LIBS})
target_include_directories(calibrate_bench PRIVATE ${OpenCV_INCLUDE_DIRS})
target_compile_options(calibrate_bench PRIVATE ${P4PCAL_WARNINGS})
target_compile_definitions(calibrate_bench PRIVATE P4PCAL_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

add_executable(splined_bench splined_bench.cc)
target_link_libraries(splined_bench PRIVATE p4pcal benchmark::benchmark)
target_compile_options(splined_bench PRIVATE ${P4PCAL_WARNINGS})

add_executable(rig_bench rig_bench.cc)
target_link_libraries(rig_bench PRIVATE p4pcal benchmark::benchmark ${OpenCV_LIBS})
target_include_directories(rig_bench PRIVATE ${OpenCV_INCLUDE_DIRS})
target_compile_options(rig_bench PRIVATE ${P4PCAL_WARNINGS})
target_compile_definitions(rig_bench PRIVATE P4PCAL_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
