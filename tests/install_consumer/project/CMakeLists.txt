# SPDX-License-Identifier: Apache-2.0
cmake_minimum_required(VERSION 3.20)
project(p4pcal_consumer LANGUAGES CXX)
find_package(p4pcal ${P4PCAL_EXPECTED_VERSION} EXACT CONFIG REQUIRED)
add_executable(consumer main.cc)
target_link_libraries(consumer PRIVATE p4pcal::p4pcal)
