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
option(RAYCODE_FUZZ "Build the libFuzzer harnesses of fuzz/ (clang; everything instrumented for ASan + UBSan)" OFF)
set(RAYCODE_CUDA "AUTO" CACHE STRING "Build the CUDA kernels: AUTO (when nvcc is found), ON, OFF")
set_property(CACHE RAYCODE_CUDA PROPERTY STRINGS AUTO ON OFF)
option(RAYCODE_PYTHON "Build the Python module raycode._raycode (nanobind; pip install . turns it on)" OFF)
set(RAYCODE_EMBREE "AUTO" CACHE STRING "Build the Embree 3 comparison peer: AUTO (when found), ON, OFF")
set_property(CACHE RAYCODE_EMBREE PROPERTY STRINGS AUTO ON OFF)

include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

# The wheel build compiles the library again: ccache, when there is one, makes that cheap.
if(RAYCODE_PYTHON AND NOT CMAKE_CXX_COMPILER_LAUNCHER)
  find_program(RAYCODE_CCACHE ccache)
  if(RAYCODE_CCACHE)
    set(CMAKE_CXX_COMPILER_LAUNCHER ${RAYCODE_CCACHE})
  endif()
endif()

find_package(TBB REQUIRED)
find_package(assimp REQUIRED)
find_package(ZLIB REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(fmt REQUIRED)
# stb (Debian's libstb-dev): stb_image_write.h and stb_easy_font.h draw and encode the images.
# Header-only and compiled into raycode (src/render/), so the installed package needs none of it.
find_path(RAYCODE_STB_INCLUDE_DIR stb_image_write.h PATH_SUFFIXES stb REQUIRED
          DOC "the folder of stb_image_write.h (libstb-dev)")

add_compile_options(-Wall -Wextra)
if(RAYCODE_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "RAYCODE_FUZZ needs clang (libFuzzer): configure with the fuzz preset")
  endif()
  # Every target gets the coverage instrumentation and the sanitizers; only the harnesses link
  # libFuzzer's main (-fsanitize=fuzzer below). A UB report aborts, so the fuzzer counts it.
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined
                      -fno-omit-frame-pointer -g)
  add_link_options(-fsanitize=address,undefined)
endif()
if(RAYCODE_NATIVE)
  add_compile_options($<$<COMPILE_LANGUAGE:CXX>:-march=native>)
endif()

# --- the library ---------------------------------------------------------------------------
file(GLOB_RECURSE RAYCODE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(raycode STATIC ${RAYCODE_SOURCES})
# Only include/ is public; src/ and cuda/ stay out of the installed interface.
target_include_directories(raycode PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
                                          $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_include_directories(raycode PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src ${CMAKE_CURRENT_SOURCE_DIR}/cuda)
target_include_directories(raycode SYSTEM PRIVATE ${RAYCODE_STB_INCLUDE_DIR})
# The wide methods' per-ISA code (src/trace/wide_kernels.hpp): each unit is built for its ISA and
# chosen at run time by what the CPU has, whatever -march the rest is built with. Only where the
# build optimizes: the units rely on inlining (flatten) to emit no shared inline function built
# for a wider ISA, which an unoptimized build does not do; there they get the flags of the rest
# (with RAYCODE_NATIVE, what the host has).
if(CMAKE_SYSTEM_PROCESSOR MATCHES "^(x86_64|AMD64|amd64)$" AND NOT CMAKE_BUILD_TYPE STREQUAL "Debug")
  set(RAYCODE_AVX2_FLAGS -mavx2 -mfma -mbmi -mbmi2)
  set_source_files_properties(src/trace/wide_avx2.cpp PROPERTIES COMPILE_OPTIONS "${RAYCODE_AVX2_FLAGS}")
  set_source_files_properties(src/trace/wide_avx512.cpp PROPERTIES COMPILE_OPTIONS
    "${RAYCODE_AVX2_FLAGS};-mavx512f;-mavx512vl;-mavx512bw;-mavx512dq")
endif()
target_link_libraries(raycode PUBLIC TBB::tbb fmt::fmt nlohmann_json::nlohmann_json
                      PRIVATE assimp::assimp ZLIB::ZLIB)
# No contraction of a*b - c*d into an FMA, in the library and in every user of its headers: the
# watertight test's edge functions are antisymmetric only when both products round alike, and
# the CUDA kernels (--fmad=false below) compute bit for bit what the CPU does.
target_compile_options(raycode PUBLIC $<$<COMPILE_LANG_AND_ID:CXX,GNU,Clang>:-ffp-contract=off>)
# The Python module is a shared object that links the static library in.
if(RAYCODE_PYTHON)
  set_target_properties(raycode PROPERTIES POSITION_INDEPENDENT_CODE ON)
endif()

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
  target_include_directories(raycode_cuda PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
                                                 $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  # --fmad=false: no contraction into FMA, so the GPU computes bit for bit what the CPU does.
  target_compile_options(raycode_cuda PRIVATE $<$<COMPILE_LANGUAGE:CUDA>:--expt-relaxed-constexpr --fmad=false>)
  target_link_libraries(raycode_cuda PUBLIC CUDA::cudart)
  target_compile_definitions(raycode PUBLIC RAYCODE_HAVE_CUDA=1)
  target_link_libraries(raycode PUBLIC raycode_cuda)
endif()

# --- Embree 3, the comparison peer (benchmarks, the CLI's bench and tests only) -----------
# raycode_embree always exists; RAYCODE_HAVE_EMBREE tells its users whether the peer is in.
set(RAYCODE_HAVE_EMBREE OFF)
if(RAYCODE_EMBREE STREQUAL "ON")
  find_package(embree 3 REQUIRED)
  set(RAYCODE_HAVE_EMBREE ON)
elseif(RAYCODE_EMBREE STREQUAL "AUTO")
  find_package(embree 3 QUIET)
  if(embree_FOUND)
    set(RAYCODE_HAVE_EMBREE ON)
  endif()
elseif(NOT RAYCODE_EMBREE STREQUAL "OFF")
  message(FATAL_ERROR "RAYCODE_EMBREE must be AUTO, ON or OFF, not '${RAYCODE_EMBREE}'")
endif()
if(RAYCODE_HAVE_EMBREE)
  file(GLOB RAYCODE_PEER_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cli/peer/*.cpp)
  add_library(raycode_embree STATIC ${RAYCODE_PEER_SOURCES})
  target_include_directories(raycode_embree PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/cli)
  target_link_libraries(raycode_embree PUBLIC raycode PRIVATE embree)
  target_compile_definitions(raycode_embree PUBLIC RAYCODE_HAVE_EMBREE=1)
else()
  add_library(raycode_embree INTERFACE)
  target_link_libraries(raycode_embree INTERFACE raycode)
endif()
message(STATUS "raycode: Embree 3 peer ${RAYCODE_HAVE_EMBREE} (RAYCODE_EMBREE=${RAYCODE_EMBREE})")

# --- the command-line tool ------------------------------------------------------------------
# Everything but main() is a library, so that the CLI fuzz harness parses with the same app.
file(GLOB RAYCODE_CLI_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cli/*.cpp)
list(REMOVE_ITEM RAYCODE_CLI_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/cli/main.cpp)
add_library(raycode_cli_app STATIC ${RAYCODE_CLI_SOURCES})
target_include_directories(raycode_cli_app PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/cli)
target_link_libraries(raycode_cli_app PUBLIC raycode raycode_embree CLI11::CLI11)
add_executable(raycode_cli ${CMAKE_CURRENT_SOURCE_DIR}/cli/main.cpp)
set_target_properties(raycode_cli PROPERTIES OUTPUT_NAME raycode RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
target_link_libraries(raycode_cli PRIVATE raycode_cli_app)

# --- the Python module (python/CMakeLists.txt; pyproject.toml builds it) ---------------------
if(RAYCODE_PYTHON)
  add_subdirectory(python)
endif()

# --- libFuzzer harnesses: one executable per fuzz/fuzz_*.cpp (docs/testing.md) ---------------
if(RAYCODE_FUZZ)
  file(GLOB RAYCODE_FUZZ_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/fuzz_*.cpp)
  add_custom_target(fuzzers)
  foreach(src ${RAYCODE_FUZZ_SOURCES})
    get_filename_component(name ${src} NAME_WE)
    add_executable(${name} ${src})
    set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/fuzz)
    target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/fuzz)
    target_link_libraries(${name} PRIVATE raycode_cli_app)
    target_link_options(${name} PRIVATE -fsanitize=fuzzer)
    add_dependencies(fuzzers ${name})
  endforeach()
endif()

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
    target_include_directories(${name} SYSTEM PRIVATE ${RAYCODE_STB_INCLUDE_DIR})  # stb_image.h
    target_link_libraries(${name} PRIVATE raycode raycode_embree GTest::gtest GTest::gtest_main)
    target_compile_definitions(${name} PRIVATE
      RAYCODE_SHARED_SCENES="${RAYCODE_SHARED_SCENES}"
      RAYCODE_CLI_PATH="$<TARGET_FILE:raycode_cli>"
      RAYCODE_SOURCE_DIR="${CMAKE_CURRENT_SOURCE_DIR}")
    add_dependencies(${name} raycode_cli)
    gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 900)
  endforeach()
  # ThreadSanitizer builds: the ITT collector that shows oneTBB's synchronization to TSan (its
  # header says how; `make test-tsan` loads it into the tests).
  if(CMAKE_CXX_FLAGS MATCHES "-fsanitize=thread")
    add_library(raycode_tbb_itt_to_tsan SHARED ${CMAKE_CURRENT_SOURCE_DIR}/tests/tsan/tbb_itt_to_tsan.cpp)
    set_target_properties(raycode_tbb_itt_to_tsan PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)
  endif()
  # The C++ example of the README, compiled and run as a test.
  add_executable(readme_example ${CMAKE_CURRENT_SOURCE_DIR}/tests/readme_example.cpp)
  target_link_libraries(readme_example PRIVATE raycode)
  add_test(NAME readme_example COMMAND readme_example)
  # The installed package as an outside project sees it: install into a prefix under the
  # build tree, then configure, build and run tests/install/consumer with find_package(raycode).
  add_test(NAME install_consumer
           COMMAND ${CMAKE_COMMAND}
                   -DBUILD_DIR=${CMAKE_BINARY_DIR}
                   -DSOURCE_DIR=${CMAKE_CURRENT_SOURCE_DIR}
                   -DWORK_DIR=${CMAKE_BINARY_DIR}/tests/install_consumer
                   -DGENERATOR=${CMAKE_GENERATOR}
                   -DCXX_COMPILER=${CMAKE_CXX_COMPILER}
                   -DCXX_LAUNCHER=${CMAKE_CXX_COMPILER_LAUNCHER}
                   "-DCXX_FLAGS=${CMAKE_CXX_FLAGS}"
                   -DBUILD_TYPE=${CMAKE_BUILD_TYPE}
                   -P ${CMAKE_CURRENT_SOURCE_DIR}/tests/install/run_consumer.cmake)
  set_tests_properties(install_consumer PROPERTIES TIMEOUT 300)
endif()

# --- install: headers, the static libraries, the CLI and a CMake package (raycode::) -------
set(RAYCODE_EXPORTED raycode)
set(RAYCODE_PACKAGE_CUDA OFF)  # raycode-config.cmake then finds CUDAToolkit for raycode_cuda
if(TARGET raycode_cuda)
  list(APPEND RAYCODE_EXPORTED raycode_cuda)
  set(RAYCODE_PACKAGE_CUDA ON)
endif()
install(TARGETS ${RAYCODE_EXPORTED} EXPORT raycode-targets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(TARGETS raycode_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/include/raycode DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
set(RAYCODE_CONFIG_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/raycode)
install(EXPORT raycode-targets NAMESPACE raycode:: DESTINATION ${RAYCODE_CONFIG_DIR})
configure_package_config_file(${CMAKE_CURRENT_SOURCE_DIR}/cmake/raycode-config.cmake.in
                              ${CMAKE_CURRENT_BINARY_DIR}/raycode-config.cmake
                              INSTALL_DESTINATION ${RAYCODE_CONFIG_DIR})
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/raycode-config-version.cmake
                                 COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/raycode-config.cmake
              ${CMAKE_CURRENT_BINARY_DIR}/raycode-config-version.cmake
        DESTINATION ${RAYCODE_CONFIG_DIR})
