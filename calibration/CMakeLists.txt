# Calibration: designs of experiments, response surfaces with ANOVA, optimisation, misfit
# statistics and campaigns of parallel runs (shared by `dibble sweep`, the calibration designs and
# the loop). Generic: it knows no DEM (the virtual tests are experiments/) and talks to dibble
# only as a program (campaigns).
add_library(dibble_calibration STATIC design.cpp campaign.cpp slurm_executor.cpp executor_file.cpp response_surface.cpp optimise.cpp misfit.cpp fit_files.cpp)
target_include_directories(dibble_calibration PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(dibble_calibration PUBLIC dibble_core Eigen3::Eigen Boost::headers NLopt::nlopt PRIVATE tomlplusplus::tomlplusplus)
