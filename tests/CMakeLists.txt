include(GoogleTest)
file(GLOB DIBBLE_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
add_executable(dibble_tests ${DIBBLE_TEST_SOURCES})
target_link_libraries(dibble_tests PRIVATE dibble_loop dibble_experiments dibble_scenario dibble_mechanism dibble_coupling dibble_calibration GTest::gtest_main)
target_compile_definitions(dibble_tests PRIVATE DIBBLE_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
                           DIBBLE_CLI="$<TARGET_FILE:dibble>")
add_dependencies(dibble_tests dibble)
gtest_discover_tests(dibble_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 900
                     # ctest runs two tests at once on two cores; 2-thread tests whose OpenMP threads
                     # spin at barriers ran 40x slower on CI (two timed out): waits sleep instead.
                     ENVIRONMENT OMP_WAIT_POLICY=PASSIVE)

# The twin experiments (tests/twin): minutes of DEM runs, in an executable of their own so that
# their limit can be generous (a test must not fail because the machine is busy).
add_executable(dibble_twin_tests twin/test_twin.cpp)
target_include_directories(dibble_twin_tests PRIVATE ${HDF5_INCLUDE_DIRS})
target_link_libraries(dibble_twin_tests PRIVATE ${HDF5_C_LIBRARIES} GTest::gtest_main)
target_compile_definitions(dibble_twin_tests PRIVATE DIBBLE_SOURCE_DIR="${CMAKE_SOURCE_DIR}" DIBBLE_CLI="$<TARGET_FILE:dibble>")
add_dependencies(dibble_twin_tests dibble)
# COST: ctest starts it first, beside the others (with -j2 it would otherwise run alone at the end).
gtest_discover_tests(dibble_twin_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 5400 COST 100000 ENVIRONMENT OMP_WAIT_POLICY=PASSIVE)

# The Python module (python/, issue #20): pytest with Debian's interpreter, against the module and
# the CLI of this build; tests/python/test_paraview.py also starts ParaView (pvbatch under xvfb-run).
if(DIBBLE_BUILD_PYTHON)
  add_test(NAME python COMMAND ${DIBBLE_PYTHON} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/python)
  set_tests_properties(python PROPERTIES TIMEOUT 2400 COST 50000
                       ENVIRONMENT "PYTHONPATH=${CMAKE_BINARY_DIR}/python;DIBBLE_CLI=$<TARGET_FILE:dibble>;DIBBLE_SOURCE_DIR=${CMAKE_SOURCE_DIR};OMP_WAIT_POLICY=PASSIVE")
  add_dependencies(dibble_tests dibble_python)
endif()

# The seed end to end, quick variant (issue #19): examples/seed/reproduce.sh --quick, then its
# report and calibration checked (tests/seed/check_report.py). Started early (COST) beside the rest,
# two runs at a time: the longest test, it takes the second core whenever the others leave it idle
# (its numbers do not depend on how many run at a time: one thread each, deterministic).
add_test(NAME seed_quick COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/seed/check_report.py ${CMAKE_SOURCE_DIR}
                                 ${CMAKE_BINARY_DIR}/seed_quick $<TARGET_FILE:dibble>)
set_tests_properties(seed_quick PROPERTIES TIMEOUT 3600 COST 90000 ENVIRONMENT "JOBS=2;THREADS=1;OMP_WAIT_POLICY=PASSIVE")
