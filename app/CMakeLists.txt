# The scenario layer (schema, validation, building a run) and the dibble CLI.
file(READ ${CMAKE_SOURCE_DIR}/examples/settle.toml DIBBLE_SETTLE)
file(READ ${CMAKE_SOURCE_DIR}/examples/bench_bed.toml DIBBLE_BENCH_BED)
file(READ ${CMAKE_SOURCE_DIR}/examples/planter_mechanism.toml DIBBLE_PLANTER)
file(READ ${CMAKE_SOURCE_DIR}/examples/planting.toml DIBBLE_PLANTING)
file(READ ${CMAKE_SOURCE_DIR}/examples/penetration.toml DIBBLE_PENETRATION)
file(READ ${CMAKE_SOURCE_DIR}/examples/blade_test.toml DIBBLE_BLADE)
file(READ ${CMAKE_SOURCE_DIR}/examples/planting_test.toml DIBBLE_PLANTING_TEST)
configure_file(builtin_scenarios.cpp.in ${CMAKE_CURRENT_BINARY_DIR}/builtin_scenarios.cpp @ONLY)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS
             ${CMAKE_SOURCE_DIR}/examples/settle.toml ${CMAKE_SOURCE_DIR}/examples/bench_bed.toml
             ${CMAKE_SOURCE_DIR}/examples/planter_mechanism.toml ${CMAKE_SOURCE_DIR}/examples/planting.toml
             ${CMAKE_SOURCE_DIR}/examples/penetration.toml ${CMAKE_SOURCE_DIR}/examples/blade_test.toml
             ${CMAKE_SOURCE_DIR}/examples/planting_test.toml)

add_library(dibble_scenario STATIC schema.cpp scenario.cpp checkpoint_changes.cpp planting_metrics.cpp measurements.cpp model_loop.cpp experiment_channels.cpp ledger.cpp diagnose.cpp ${CMAKE_CURRENT_BINARY_DIR}/builtin_scenarios.cpp)
target_include_directories(dibble_scenario PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(dibble_scenario PUBLIC dibble_dem dibble_mechanism dibble_coupling dibble_calibration tomlplusplus::tomlplusplus)

add_executable(dibble main.cpp cmd_run.cpp cmd_info.cpp cmd_bench.cpp cmd_mesh.cpp cmd_mechanism.cpp cmd_sweep.cpp cmd_calibrate.cpp cmd_loop.cpp)
target_link_libraries(dibble PRIVATE dibble_scenario dibble_calibration CLI11::CLI11)
target_compile_definitions(dibble PRIVATE DIBBLE_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
