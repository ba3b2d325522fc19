# The scenario layer: the schema of scenario files, loading and validation, building a run from a
# scenario, and the built-in scenarios. Knows the DEM, the mechanism and the coupling; nothing of
# experiments or the model-vs-measurement loop.

# The built-in scenarios, NAME=FILE under examples/: `builtin:NAME` from any directory.
set(DIBBLE_BUILTIN_SCENARIOS
    settle=settle.toml bench_bed=bench_bed.toml planter=planter_mechanism.toml planting=planting.toml
    penetration=penetration.toml blade=blade_test.toml planting_test=planting_test.toml)
set(DIBBLE_BUILTIN_ENTRIES "")
foreach(entry ${DIBBLE_BUILTIN_SCENARIOS})
  string(REPLACE "=" ";" parts ${entry})
  list(GET parts 0 name)
  list(GET parts 1 file)
  file(READ ${CMAKE_SOURCE_DIR}/examples/${file} text)
  string(APPEND DIBBLE_BUILTIN_ENTRIES
         "    static const char ${name}[] = R\"DIBBLE_RAW(${text})DIBBLE_RAW\";\n    reg.add(\"${name}\", ${name});\n")
  set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/examples/${file})
endforeach()
configure_file(builtin_scenarios.cpp.in ${CMAKE_CURRENT_BINARY_DIR}/builtin_scenarios.cpp @ONLY)

add_library(dibble_scenario STATIC schema.cpp scenario.cpp checkpoint_changes.cpp ${CMAKE_CURRENT_BINARY_DIR}/builtin_scenarios.cpp)
target_include_directories(dibble_scenario PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(dibble_scenario PUBLIC dibble_core dibble_dem dibble_mechanism dibble_coupling tomlplusplus::tomlplusplus)
