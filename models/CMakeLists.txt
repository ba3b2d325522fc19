# The effect library. Every file in effects/ registers itself; the library is linked whole
# (WHOLE_ARCHIVE) so no registrar is dropped by the linker. Adding an effect = adding one file here.
file(GLOB DIBBLE_EFFECT_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/effects/*.cpp)

# Built-in data files, embedded so a scenario can name "builtin:seed" from any directory.
file(READ ${CMAKE_CURRENT_SOURCE_DIR}/data/seed_materials.toml DIBBLE_SEED_MATERIALS)
configure_file(builtin_data.cpp.in ${CMAKE_CURRENT_BINARY_DIR}/builtin_data.cpp @ONLY)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS data/seed_materials.toml)

add_library(dibble_models_impl STATIC
  effect_registry.cpp material.cpp contact_law.cpp bond_lanes.cpp
  ${CMAKE_CURRENT_BINARY_DIR}/builtin_data.cpp
  ${DIBBLE_EFFECT_SOURCES})
target_include_directories(dibble_models_impl PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(dibble_models_impl PUBLIC Eigen3::Eigen dibble_core)
set_target_properties(dibble_models_impl PROPERTIES POSITION_INDEPENDENT_CODE ON)

add_library(dibble_models INTERFACE)
target_link_libraries(dibble_models INTERFACE "$<LINK_LIBRARY:WHOLE_ARCHIVE,dibble_models_impl>")
