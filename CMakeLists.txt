cmake_minimum_required(VERSION 3.25)
project(dibble VERSION 0.1.0 LANGUAGES C CXX)  # C: FindHDF5 needs it

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()
# No -ffast-math: results must be bitwise reproducible and IEEE-correct.
set(CMAKE_CXX_FLAGS_RELEASE "-O3 -DNDEBUG")

option(DIBBLE_BUILD_TESTS "Build the test suite" ON)
option(DIBBLE_BUILD_BENCH "Build the Google Benchmark suite" ON)
option(DIBBLE_BUILD_PYTHON "Build the Python module (python/, pybind11)" ON)
option(DIBBLE_FUZZ "Build the libFuzzer targets in tests/fuzz (clang; the fuzz preset)" OFF)
set(DIBBLE_SANITIZE "" CACHE STRING "Sanitizers for every target: address,undefined or thread (the asan and tsan presets)")

# Sanitizer builds (issue #16): the asan preset (GCC, AddressSanitizer + UBSan, every UB report
# fatal so that a test fails on it) and the tsan preset (clang with LLVM's libomp, whose Archer
# tool tells ThreadSanitizer about OpenMP's barriers and tasks: without it every barrier is a
# false race). scripts/sanitize.sh builds them and runs the tests that fit CI's time.
if(DIBBLE_SANITIZE)
  add_compile_options(-fsanitize=${DIBBLE_SANITIZE} -fno-omit-frame-pointer -g)
  add_link_options(-fsanitize=${DIBBLE_SANITIZE})
  if(DIBBLE_SANITIZE MATCHES "undefined")
    add_compile_options(-fno-sanitize-recover=undefined)
  endif()
endif()
if(DIBBLE_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "DIBBLE_FUZZ needs clang (libFuzzer): cmake --preset fuzz")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer -g)
  add_link_options(-fsanitize=address,undefined)
endif()

if(DIBBLE_SANITIZE OR DIBBLE_FUZZ)
  set(DIBBLE_BUILD_PYTHON OFF)  # a sanitized extension needs a sanitized interpreter
endif()
if(DIBBLE_BUILD_PYTHON)
  # The libraries go into the Python extension too: position-independent code, without semantic
  # interposition so that GCC still inlines across the libraries' own functions as before.
  set(CMAKE_POSITION_INDEPENDENT_CODE ON)
  add_compile_options(-fno-semantic-interposition)
endif()

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(HDF5 REQUIRED COMPONENTS C)
find_package(tomlplusplus REQUIRED)
find_package(CLI11 REQUIRED)
find_package(OpenMP REQUIRED COMPONENTS CXX)
find_package(assimp REQUIRED)
find_package(benchmark REQUIRED)
find_package(GTest REQUIRED)
find_package(Bullet REQUIRED CONFIGS BulletConfig-float64.cmake)
find_package(NLopt REQUIRED)            # calibration: optimisation on response surfaces
find_package(Boost 1.74 REQUIRED)       # calibration: F distribution (Boost.Math, header only)

add_compile_options(-Wall -Wextra -Wno-unused-parameter)
# Neither changes a result (no errno is read after a math call, no floating-point trap is enabled);
# both let GCC vectorise loops with square roots and selects (core/simd_variants.h).
add_compile_options(-fno-math-errno -fno-trapping-math)
# No fused multiply-add unless written: GCC contracts a * b + c into one by default wherever the
# target has FMA (the AVX-512 variants of core/simd_variants.h do; so do other architectures), and
# one rounding instead of two would make results depend on the machine.
add_compile_options(-ffp-contract=off)

# Version string and git describe, recorded in every results file.
execute_process(COMMAND git describe --always --dirty WORKING_DIRECTORY ${CMAKE_SOURCE_DIR}
                OUTPUT_VARIABLE DIBBLE_GIT OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
if(NOT DIBBLE_GIT)
  set(DIBBLE_GIT "unknown")
endif()
configure_file(dem/version.h.in ${CMAKE_BINARY_DIR}/generated/dibble_version.h @ONLY)

add_subdirectory(core)
add_subdirectory(models)
add_subdirectory(dem)
add_subdirectory(mechanism)
add_subdirectory(coupling)
add_subdirectory(calibration)
add_subdirectory(scenario)
add_subdirectory(experiments)
add_subdirectory(loop)
add_subdirectory(app)
if(DIBBLE_BUILD_PYTHON)
  add_subdirectory(python)
endif()

if(DIBBLE_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(DIBBLE_BUILD_BENCH)
  add_subdirectory(bench)
endif()
if(DIBBLE_FUZZ)
  add_subdirectory(tests/fuzz)
endif()
