cmake_minimum_required(VERSION 3.25)
project(raycode VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

option(RAYCODE_NATIVE "Compile for the host CPU (-march=native)" ON)
option(RAYCODE_TESTS "Build the tests" ON)
option(RAYCODE_BENCH "Build the Google Benchmark suite" ON)
set(RAYCODE_CUDA "AUTO" CACHE STRING "Build the CUDA kernels: AUTO (when nvcc is found), ON, OFF")

find_package(TBB REQUIRED)
find_package(assimp REQUIRED)
find_package(ZLIB REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(fmt REQUIRED)
find_package(embree 3 REQUIRED)
find_path(STB_INCLUDE_DIR stb_image_write.h PATH_SUFFIXES stb REQUIRED)

add_compile_options(-Wall -Wextra -Wno-unused-parameter)
if(RAYCODE_NATIVE)
  add_compile_options($<$<COMPILE_LANGUAGE:CXX>:-march=native>)
endif()

# --- the library ---------------------------------------------------------------------------
file(GLOB_RECURSE RAYCODE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(raycode STATIC ${RAYCODE_SOURCES})
target_include_directories(raycode PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_include_directories(raycode PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src ${CMAKE_CURRENT_SOURCE_DIR}/cuda ${STB_INCLUDE_DIR})
target_link_libraries(raycode PUBLIC TBB::tbb fmt::fmt nlohmann_json::nlohmann_json
                      PRIVATE assimp::assimp ZLIB::ZLIB)

# --- CUDA kernels (cuda/ holds thin __global__ wrappers around the shared headers) --------
set(RAYCODE_HAVE_CUDA OFF)
if(NOT RAYCODE_CUDA STREQUAL "OFF")
  include(CheckLanguage)
  check_language(CUDA)
  if(CMAKE_CUDA_COMPILER)
    if(NOT DEFINED CMAKE_CUDA_ARCHITECTURES)
      set(CMAKE_CUDA_ARCHITECTURES 90)  # H100/H200, the lent device
    endif()
    enable_language(CUDA)
    set(RAYCODE_HAVE_CUDA ON)
  elseif(RAYCODE_CUDA STREQUAL "ON")
    message(FATAL_ERROR "RAYCODE_CUDA=ON but no CUDA compiler was found")
  endif()
endif()
file(GLOB RAYCODE_CUDA_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cuda/*.cu)
if(RAYCODE_HAVE_CUDA AND RAYCODE_CUDA_SOURCES)
  find_package(CUDAToolkit REQUIRED)
  add_library(raycode_cuda STATIC ${RAYCODE_CUDA_SOURCES})
  # Device code is C++17 (CMake 3.25 cannot ask nvcc 13 for C++20); the shared headers keep to it.
  set_target_properties(raycode_cuda PROPERTIES CUDA_STANDARD 17 CUDA_SEPARABLE_COMPILATION OFF)
  target_include_directories(raycode_cuda PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
  # --fmad=false: no contraction into FMA, so the GPU computes bit for bit what the CPU does.
  target_compile_options(raycode_cuda PRIVATE $<$<COMPILE_LANGUAGE:CUDA>:--expt-relaxed-constexpr --fmad=false>)
  target_link_libraries(raycode_cuda PUBLIC CUDA::cudart)
  target_compile_definitions(raycode PUBLIC RAYCODE_HAVE_CUDA=1)
  target_link_libraries(raycode PUBLIC raycode_cuda)
endif()

# --- Embree 3, the comparison peer (benchmarks, the CLI's bench and tests only) -----------
file(GLOB RAYCODE_PEER_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bench/peer/*.cpp)
add_library(raycode_embree STATIC ${RAYCODE_PEER_SOURCES})
target_include_directories(raycode_embree PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/bench)
target_link_libraries(raycode_embree PUBLIC raycode PRIVATE embree)

# --- the command-line tool ------------------------------------------------------------------
file(GLOB RAYCODE_CLI_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cli/*.cpp)
add_executable(raycode_cli ${RAYCODE_CLI_SOURCES})
set_target_properties(raycode_cli PROPERTIES OUTPUT_NAME raycode RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
target_link_libraries(raycode_cli PRIVATE raycode raycode_embree CLI11::CLI11)

# --- benchmarks -----------------------------------------------------------------------------
if(RAYCODE_BENCH)
  find_package(benchmark REQUIRED)
  file(GLOB RAYCODE_BENCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bench/*.cpp)
  if(RAYCODE_BENCH_SOURCES)
    add_executable(raycode_bench ${RAYCODE_BENCH_SOURCES})
    set_target_properties(raycode_bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
    target_link_libraries(raycode_bench PRIVATE raycode raycode_embree benchmark::benchmark)
  endif()
endif()

# --- tests: one GoogleTest executable per tests/test_*.cpp ----------------------------------
if(RAYCODE_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  include(GoogleTest)
  set(RAYCODE_SHARED_SCENES "${CMAKE_CURRENT_SOURCE_DIR}/../shared/scenes" CACHE PATH "benchmark scenes")
  file(GLOB RAYCODE_TESTS_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/tests/test_*.cpp)
  foreach(src ${RAYCODE_TESTS_SOURCES})
    get_filename_component(name ${src} NAME_WE)
    add_executable(${name} ${src} ${CMAKE_CURRENT_SOURCE_DIR}/tests/support.cpp)
    target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/tests)
    target_link_libraries(${name} PRIVATE raycode raycode_embree GTest::gtest GTest::gtest_main)
    target_compile_definitions(${name} PRIVATE
      RAYCODE_SHARED_SCENES="${RAYCODE_SHARED_SCENES}"
      RAYCODE_CLI_PATH="$<TARGET_FILE:raycode_cli>"
      RAYCODE_SOURCE_DIR="${CMAKE_CURRENT_SOURCE_DIR}")
    add_dependencies(${name} raycode_cli)
    gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 900)
  endforeach()
  # The C++ example of the README, compiled and run as a test.
  add_executable(readme_example ${CMAKE_CURRENT_SOURCE_DIR}/tests/readme_example.cpp)
  target_link_libraries(readme_example PRIVATE raycode)
  add_test(NAME readme_example COMMAND readme_example)
endif()
