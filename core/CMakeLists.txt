# Header-only pieces every module shares: the registry of named kinds (with the one "unknown X"
# message), the CSV reading of result tables, the platform-independent random numbers.
add_library(dibble_core INTERFACE)
target_include_directories(dibble_core INTERFACE ${CMAKE_CURRENT_SOURCE_DIR})
