# The Python module (issue #20): `import dibble` with Debian's /usr/bin/python3 and
# PYTHONPATH=build/python. A C++ extension `dibble._dibble` (pybind11, from Debian's pybind11-dev)
# plus the pure-Python package python/dibble/ (results via h5py, tables, the loop's verbs).
set(PYBIND11_FINDPYTHON ON)
if(NOT Python_EXECUTABLE AND EXISTS /usr/bin/python3)
  # Debian's interpreter, not an earlier python3 on PATH (pyenv) that cannot see Debian's numpy.
  set(Python_EXECUTABLE /usr/bin/python3)
endif()
find_package(pybind11 2.10 CONFIG REQUIRED)

set(DIBBLE_PY_DIR ${CMAKE_BINARY_DIR}/python/dibble)
pybind11_add_module(dibble_python MODULE py_module.cpp py_scenario.cpp py_run.cpp py_loop.cpp)
set_target_properties(dibble_python PROPERTIES OUTPUT_NAME _dibble LIBRARY_OUTPUT_DIRECTORY ${DIBBLE_PY_DIR})
target_link_libraries(dibble_python PRIVATE dibble_loop dibble_experiments dibble_scenario dibble_calibration)
# The loop's campaigns launch the CLI: the one built beside the module (DIBBLE_PROGRAM overrides).
target_compile_definitions(dibble_python PRIVATE DIBBLE_CLI_PATH="$<TARGET_FILE:dibble>")
add_dependencies(dibble_python dibble)

# The pure-Python part, copied beside the extension at every build.
file(GLOB DIBBLE_PY_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/dibble/*.py)
add_custom_target(dibble_python_files ALL
                  COMMAND ${CMAKE_COMMAND} -E make_directory ${DIBBLE_PY_DIR}
                  COMMAND ${CMAKE_COMMAND} -E copy_if_different ${DIBBLE_PY_SOURCES} ${DIBBLE_PY_DIR}
                  DEPENDS ${DIBBLE_PY_SOURCES} COMMENT "dibble Python package -> ${DIBBLE_PY_DIR}")
add_dependencies(dibble_python dibble_python_files)
# The interpreter the tests run pytest with (tests/CMakeLists.txt).
set(DIBBLE_PYTHON ${Python_EXECUTABLE} CACHE INTERNAL "the Python interpreter of the module")
