# The Python extension raycode._raycode (nanobind), built when RAYCODE_PYTHON is ON: by
# scikit-build-core for `pip install .` (pyproject.toml), or in a plain CMake build for work on
# the bindings. Only the "python" install component goes into the wheel.
find_package(Python 3.9 REQUIRED COMPONENTS Interpreter Development.Module)
execute_process(COMMAND "${Python_EXECUTABLE}" -m nanobind --cmake_dir
                OUTPUT_STRIP_TRAILING_WHITESPACE OUTPUT_VARIABLE nanobind_ROOT
                RESULT_VARIABLE nanobind_found)
if(NOT nanobind_found EQUAL 0)
  message(FATAL_ERROR "RAYCODE_PYTHON: nanobind is not installed for ${Python_EXECUTABLE} "
                      "(pip install nanobind, or scripts/requirements.txt)")
endif()
find_package(nanobind CONFIG REQUIRED)

file(GLOB RAYCODE_PYTHON_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
# STABLE_ABI where the Python allows it (3.12+), NB_STATIC: nanobind's runtime inside the module.
nanobind_add_module(_raycode NB_STATIC STABLE_ABI ${RAYCODE_PYTHON_SOURCES})
target_link_libraries(_raycode PRIVATE raycode)
target_include_directories(_raycode PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
# The module lands beside a copy of the package's Python files, so that the build tree itself is
# importable (PYTHONPATH=<build>/python) and stubgen sees the module where the wheel puts it.
set(RAYCODE_PY_PACKAGE_DIR ${CMAKE_CURRENT_BINARY_DIR}/raycode)
set_target_properties(_raycode PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${RAYCODE_PY_PACKAGE_DIR})
file(GLOB RAYCODE_PY_FILES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/raycode/*.py
     ${CMAKE_CURRENT_SOURCE_DIR}/raycode/py.typed)
add_custom_command(TARGET _raycode POST_BUILD
                   COMMAND ${CMAKE_COMMAND} -E copy_if_different ${RAYCODE_PY_FILES} ${RAYCODE_PY_PACKAGE_DIR}
                   COMMENT "copying the raycode package beside _raycode")
# Type stubs of the extension: nanobind's stubgen imports the module just built, alone (not the
# package, whose numpy the build environment need not have).
nanobind_add_stub(_raycode_stub MODULE _raycode OUTPUT ${RAYCODE_PY_PACKAGE_DIR}/_raycode.pyi
                  PYTHON_PATH ${RAYCODE_PY_PACKAGE_DIR} DEPENDS _raycode)

install(TARGETS _raycode LIBRARY DESTINATION raycode COMPONENT python)
install(FILES ${RAYCODE_PY_PACKAGE_DIR}/_raycode.pyi DESTINATION raycode COMPONENT python)
