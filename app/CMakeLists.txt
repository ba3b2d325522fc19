# The dibble CLI: main.cpp wires the verbs (CLI11) to the libraries; each cmd_*.cpp parses nothing
# itself and calls one library (scenario/, experiments/, loop/, calibration/).
add_executable(dibble main.cpp cmd_run.cpp cmd_info.cpp cmd_bench.cpp cmd_mesh.cpp cmd_mechanism.cpp cmd_sweep.cpp cmd_calibrate.cpp)
target_link_libraries(dibble PRIVATE dibble_loop dibble_experiments dibble_scenario dibble_calibration CLI11::CLI11)
target_compile_definitions(dibble PRIVATE DIBBLE_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
