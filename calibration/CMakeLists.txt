# Calibration and campaigns: designs of experiments, campaigns of parallel runs (shared by
# `dibble sweep` and the calibration designs). Knows the DEM only through the dibble program.
add_library(dibble_calibration STATIC design.cpp campaign.cpp response_surface.cpp optimise.cpp repose.cpp shear.cpp misfit.cpp)
target_include_directories(dibble_calibration PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(dibble_calibration PUBLIC dibble_dem Eigen3::Eigen Boost::headers NLopt::nlopt)
