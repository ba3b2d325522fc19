# The model-vs-measurement loop: measurement files, channels read from runs, model versions, the
# run pool and the model's scatter, misfit tables, compare, diagnose, recalibrate (on
# calibration/'s designs, fits and optimiser), synthesize, the ledger.
add_library(dibble_loop STATIC measurements.cpp channels.cpp model_version.cpp runs.cpp misfit_table.cpp model_info.cpp
            diagnose.cpp ensemble_check.cpp noise_model.cpp inference.cpp surface_fit.cpp response_noise.cpp ledger.cpp session.cpp verbs.cpp recalibrate.cpp synthesize.cpp)
target_include_directories(dibble_loop PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(dibble_loop PUBLIC dibble_experiments dibble_calibration)
