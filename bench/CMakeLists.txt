add_executable(pose_bench pose_bench.cc)
target_link_libraries(pose_bench PRIVATE p4pcal benchmark::benchmark ${OpenCV_LIBS})
target_include_directories(pose_bench PRIVATE ${OpenCV_INCLUDE_DIRS})
target_compile_options(pose_bench PRIVATE ${P4PCAL_WARNINGS})
