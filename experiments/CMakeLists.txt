# Experiment types: one self-registered file per built-in type (repose, shear, penetration,
# blade, planting), the types a measurement file declares in TOML (declared_type), and the
# readers of finished runs they share. Linked whole (WHOLE_ARCHIVE), as the effect library is, so
# no registrar is dropped: adding a type is adding one file here.
file(GLOB DIBBLE_EXPERIMENT_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(dibble_experiments_impl STATIC ${DIBBLE_EXPERIMENT_SOURCES})
target_include_directories(dibble_experiments_impl PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(dibble_experiments_impl PUBLIC dibble_core dibble_scenario dibble_calibration)
target_compile_definitions(dibble_experiments_impl PRIVATE DIBBLE_SOURCE_DIR="${CMAKE_SOURCE_DIR}")

add_library(dibble_experiments INTERFACE)
target_link_libraries(dibble_experiments INTERFACE "$<LINK_LIBRARY:WHOLE_ARCHIVE,dibble_experiments_impl>")
