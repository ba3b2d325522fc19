# Mechanism-DEM co-simulation: the only module that knows both the DEM and the (Bullet) mechanism.
add_library(dibble_coupling STATIC coupling.cpp coupling_state.cpp planter_driver.cpp)
target_include_directories(dibble_coupling PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(dibble_coupling PUBLIC dibble_dem dibble_mechanism)
