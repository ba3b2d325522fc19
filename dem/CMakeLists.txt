# The soil solver. Knows nothing of Bullet (the mechanism); coupling/ joins the two.
add_library(dibble_dem STATIC
  particles.cpp bonds.cpp walls.cpp neighbor.cpp system.cpp timestep.cpp factories.cpp size_distribution.cpp sensors.cpp
  h5_writer.cpp simulation.cpp trimesh.cpp mesh_body.cpp mesh_walls.cpp mesh_shapes.cpp mesh_io.cpp surface_map.cpp
  state_archive.cpp checkpoint.cpp checkpoint_run.cpp h5_reader.cpp)
target_include_directories(dibble_dem PUBLIC ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_BINARY_DIR}/generated
                           ${HDF5_INCLUDE_DIRS})
target_link_libraries(dibble_dem PUBLIC dibble_core dibble_models OpenMP::OpenMP_CXX ${HDF5_C_LIBRARIES} assimp::assimp)
