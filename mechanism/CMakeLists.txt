# The planter mechanism: a Bullet (float64) multibody model. Knows nothing of the DEM.
add_library(dibble_mechanism STATIC drive.cpp cam.cpp mass_properties.cpp planter.cpp)
target_include_directories(dibble_mechanism PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}
                           ${BULLET_ROOT_DIR}/${BULLET_INCLUDE_DIR})
target_compile_definitions(dibble_mechanism PUBLIC BT_USE_DOUBLE_PRECISION)
target_link_directories(dibble_mechanism PUBLIC ${BULLET_ROOT_DIR}/${BULLET_LIBRARY_DIRS})
target_link_libraries(dibble_mechanism PUBLIC Eigen3::Eigen BulletDynamics-float64 BulletCollision-float64
                      LinearMath-float64)
