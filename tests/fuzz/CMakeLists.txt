# Fuzz targets (issue #16), built with clang's libFuzzer when DIBBLE_FUZZ is on (the `fuzz`
# preset: clang, -fsanitize=fuzzer-no-link,address,undefined for every library). bench/fuzz.sh
# runs each for a fixed time from its corpus in tests/fuzz/corpus/TARGET and keeps what it finds.
foreach(target scenario mesh measurements checkpoint)
  add_executable(fuzz_${target} fuzz_${target}.cpp)
  target_link_libraries(fuzz_${target} PRIVATE dibble_loop dibble_experiments dibble_scenario dibble_coupling)
  target_compile_definitions(fuzz_${target} PRIVATE DIBBLE_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
  target_compile_options(fuzz_${target} PRIVATE -fsanitize=fuzzer)
  target_link_options(fuzz_${target} PRIVATE -fsanitize=fuzzer)
endforeach()
