# SPDX-License-Identifier: Apache-2.0
# libFuzzer targets (clang), built with -DP4PCAL_FUZZ=ON: `make fuzz` builds them in build-asan/ (the sanitize build)
# and runs each on its corpus for a fixed number of runs (FUZZ_RUNS); docs/reliability.md says
# how to run them longer.
foreach(name fuzz_design fuzz_camera_file fuzz_target_spec fuzz_corners_file fuzz_image_detect)
  add_executable(${name} ${name}.cc)
  target_link_libraries(${name} PRIVATE p4pcal)
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_options(${name} PRIVATE -fsanitize=fuzzer)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
endforeach()
