# An outside project using an installed raycode (tests/install/run_consumer.cmake builds it).
cmake_minimum_required(VERSION 3.25)
project(raycode_consumer LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)

find_package(raycode 0.1 REQUIRED)
add_executable(raycode_consumer main.cpp)
target_link_libraries(raycode_consumer PRIVATE raycode::raycode)
