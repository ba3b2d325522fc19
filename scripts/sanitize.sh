#!/usr/bin/env bash
# The test suite under the sanitizers (issue #16):
#   asan: AddressSanitizer + UndefinedBehaviorSanitizer (GCC, -O1 -g; every UB report fatal) on
#         the unit tests but the long DEM runs listed in LONG below (they run in Release in
#         scripts/test.sh; under ASan they would take hours). The CLI the tests start is the
#         sanitized one too, so its errors fail the tests that run it.
#   tsan: ThreadSanitizer (clang, LLVM's libomp with its Archer tool, which tells TSan about
#         OpenMP's barriers) on the tests that run OpenMP loops with two threads.
# Usage: scripts/sanitize.sh [asan|tsan|all]   (default all; CI runs all: see .ci/run)
# Prints each run's ctest summary; exits non-zero on any sanitizer report or failed test.
set -euo pipefail
cd "$(dirname "$0")/.."
WHAT=${1:-all}
SUPP=$PWD/tests/sanitizers/lsan.supp  # a one-time allocation in Debian's assimp (see the file)

# Release times over 5 s (ctest in build/): a sanitized run of these is hours, not minutes.
LONG='Twin|NOT_BUILT|CustomExperiment\.DeclaredPunch|Inference\.IntervalsCover|Inference\.FalseAlarm|Repose\.|Shear\.'
LONG+='|SurfaceFit\.ProfileIntervals|ResponseSurface\.CalibrateCommands|Sweep\.|Coupling\.FreeBody|MeshBed\.BoxMeshBed'
LONG+='|NoiseModel\.Whitened|Coupling\.ResultsConverge|MeshContact\.CoarseAndFine|MeshBody\.ExternalDriving|Coupling\.MotorWork'
LONG+='|Slurm\.SweepAndDesign'  # repose runs on both executors (the other Slurm tests run sanitized)
LONG+='|seed_quick'  # the seed end to end (examples/seed/reproduce.sh --quick): 28 min in CI's Release part
LONG+='|RecalibrateReplicates\.DesignPoints'  # 16 s in Release (9 punch runs)
LONG+='|KeptScatter'  # 30 s in Release (18 small repose runs)
LONG+='|FromBeds|BedsFolder'  # 18 and 15 s in Release (punch beds and probes)
# The tests whose systems step on two OpenMP threads (their names say so), and the bonded and
# mesh-bed determinism runs.
THREADED='TwoThread|ThreadCount|BitwiseIdentical|Bonds\.DeterministicForAThreadCount|Solver\.TwoRuns|Checkpoint\.'

run_asan() {
  cmake --preset asan > build-asan.configure.log 2>&1 || { cat build-asan.configure.log; exit 1; }
  rm -f build-asan.configure.log
  cmake --build --preset asan --target dibble dibble_tests
  echo "sanitize: AddressSanitizer + UBSan, every unit test but the long DEM runs"
  ASAN_OPTIONS=detect_leaks=1:abort_on_error=1:detect_stack_use_after_return=1 \
  UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 LSAN_OPTIONS=suppressions=$SUPP \
    ctest --test-dir build-asan -j2 -E "$LONG" --timeout 1800 --output-on-failure
}

run_tsan() {
  local archer
  archer=$(ls /usr/lib/llvm-*/lib/libarcher.so 2>/dev/null | head -1)
  [ -n "$archer" ] || { echo "sanitize: libarcher.so missing (apt-get install libomp-dev)"; exit 1; }
  cmake --preset tsan > build-tsan.configure.log 2>&1 || { cat build-tsan.configure.log; exit 1; }
  rm -f build-tsan.configure.log
  cmake --build --preset tsan --target dibble dibble_tests
  local tsan="suppressions=$PWD/tests/sanitizers/tsan.supp"
  # The setup's own check first: a known race must be reported, a reduction not.
  clang++ -fopenmp=libomp -fsanitize=thread -g -O1 tests/sanitizers/tsan_canary.cpp -o build-tsan/tsan_canary
  local canary
  canary=$(OMP_TOOL_LIBRARIES=$archer TSAN_OPTIONS="$tsan" ./build-tsan/tsan_canary 2>&1 || true)
  if ! grep -q "tsan_canary.cpp:9:" <<< "$canary" || grep -q "tsan_canary.cpp:11:" <<< "$canary"; then
    echo "sanitize: ThreadSanitizer does not see the canary's race (or reports its reduction): the setup is broken"
    echo "$canary" | head -30
    exit 1
  fi
  echo "sanitize: ThreadSanitizer, the tests that step on two OpenMP threads (the canary's race is seen)"
  OMP_TOOL_LIBRARIES=$archer ARCHER_OPTIONS=verbose=0 TSAN_OPTIONS="halt_on_error=1:second_deadlock_stack=1:$tsan" \
    ctest --test-dir build-tsan -j1 -R "$THREADED" -E "NOT_BUILT" --timeout 1800 --output-on-failure
}

case $WHAT in
  asan) run_asan ;;
  tsan) run_tsan ;;
  all) run_asan && run_tsan ;;
  *) echo "usage: scripts/sanitize.sh [asan|tsan|all]"; exit 2 ;;
esac
