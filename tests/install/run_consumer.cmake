# Installs the build tree BUILD_DIR into a fresh prefix under WORK_DIR, then configures, builds
# and runs tests/install/consumer against it through find_package(raycode), as an outside
# project would. Run by CTest (install_consumer):
#   cmake -DBUILD_DIR=.. -DSOURCE_DIR=.. -DWORK_DIR=.. -DGENERATOR=.. [-DCXX_COMPILER=..]
#         [-DCXX_LAUNCHER=..] [-DCXX_FLAGS=..] [-DBUILD_TYPE=..] -P run_consumer.cmake
foreach(var BUILD_DIR SOURCE_DIR WORK_DIR GENERATOR)
  if(NOT DEFINED ${var} OR "${${var}}" STREQUAL "")
    message(FATAL_ERROR "run_consumer.cmake: -D${var}=... is required")
  endif()
endforeach()
if(NOT BUILD_TYPE)
  set(BUILD_TYPE Release)
endif()
set(prefix ${WORK_DIR}/prefix)
set(consumer_build ${WORK_DIR}/build)
file(REMOVE_RECURSE ${WORK_DIR})
file(MAKE_DIRECTORY ${WORK_DIR})

function(run what)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "install_consumer: ${what} failed (${rc}):\n${out}\n${err}")
  endif()
  message(STATUS "install_consumer: ${what}: ok\n${out}")
endfunction()

run("install" ${CMAKE_COMMAND} --install ${BUILD_DIR} --prefix ${prefix})

# The installed interface names no path of the source or build tree (src/, cuda/, stb, ...).
file(GLOB target_files ${prefix}/lib*/cmake/raycode/raycode-targets*.cmake)
if(NOT target_files)
  message(FATAL_ERROR "install_consumer: no raycode-targets*.cmake under ${prefix}")
endif()
foreach(f ${target_files})
  file(READ ${f} text)
  foreach(tree ${SOURCE_DIR} ${BUILD_DIR})
    string(FIND "${text}" "${tree}" at)
    if(NOT at EQUAL -1)
      message(FATAL_ERROR "install_consumer: ${f} names the tree ${tree}")
    endif()
  endforeach()
endforeach()

set(configure_args -S ${SOURCE_DIR}/tests/install/consumer -B ${consumer_build} -G ${GENERATOR}
    -DCMAKE_BUILD_TYPE=${BUILD_TYPE} -DCMAKE_PREFIX_PATH=${prefix}
    -DCMAKE_FIND_USE_PACKAGE_REGISTRY=OFF)
if(CXX_COMPILER)
  list(APPEND configure_args -DCMAKE_CXX_COMPILER=${CXX_COMPILER})
endif()
if(CXX_LAUNCHER)
  list(APPEND configure_args -DCMAKE_CXX_COMPILER_LAUNCHER=${CXX_LAUNCHER})
endif()
# The flags raycode was built with (the debug preset's sanitizers must link in the consumer too).
if(CXX_FLAGS)
  list(APPEND configure_args "-DCMAKE_CXX_FLAGS=${CXX_FLAGS}")
endif()
run("configure the consumer" ${CMAKE_COMMAND} ${configure_args})

# The package found is the one just installed.
file(STRINGS ${consumer_build}/CMakeCache.txt found REGEX "^raycode_DIR:")
string(FIND "${found}" "${prefix}/" at)
if(at EQUAL -1)
  message(FATAL_ERROR "install_consumer: found raycode elsewhere: ${found}")
endif()

run("build the consumer" ${CMAKE_COMMAND} --build ${consumer_build})
run("run the consumer" ${consumer_build}/raycode_consumer)
