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
# Every file of the package but the extension itself: its modules, sub-packages (report/) and
# their data (the schema, the page's template and CSS), at the same relative paths.
file(GLOB_RECURSE RAYCODE_PY_FILES CONFIGURE_DEPENDS RELATIVE ${CMAKE_CURRENT_SOURCE_DIR}/raycode
     ${CMAKE_CURRENT_SOURCE_DIR}/raycode/*.py ${CMAKE_CURRENT_SOURCE_DIR}/raycode/py.typed
     ${CMAKE_CURRENT_SOURCE_DIR}/raycode/*.json ${CMAKE_CURRENT_SOURCE_DIR}/raycode/*.j2
     ${CMAKE_CURRENT_SOURCE_DIR}/raycode/*.css)
set(RAYCODE_PY_COPY_COMMANDS)
foreach(rel ${RAYCODE_PY_FILES})
  get_filename_component(rel_dir ${rel} DIRECTORY)
  list(APPEND RAYCODE_PY_COPY_COMMANDS
       COMMAND ${CMAKE_COMMAND} -E make_directory ${RAYCODE_PY_PACKAGE_DIR}/${rel_dir}
       COMMAND ${CMAKE_COMMAND} -E copy_if_different ${CMAKE_CURRENT_SOURCE_DIR}/raycode/${rel}
               ${RAYCODE_PY_PACKAGE_DIR}/${rel})
endforeach()
add_custom_command(TARGET _raycode POST_BUILD ${RAYCODE_PY_COPY_COMMANDS}
                   COMMENT "copying the raycode package beside _raycode")
# Type stubs of the extension: nanobind's stubgen imports the module just built, alone (not the
# package, whose numpy the build environment need not have).
nanobind_add_stub(_raycode_stub MODULE _raycode OUTPUT ${RAYCODE_PY_PACKAGE_DIR}/_raycode.pyi
                  PYTHON_PATH ${RAYCODE_PY_PACKAGE_DIR} DEPENDS _raycode)

install(TARGETS _raycode LIBRARY DESTINATION raycode COMPONENT python)
install(FILES ${RAYCODE_PY_PACKAGE_DIR}/_raycode.pyi DESTINATION raycode COMPONENT python)
