#!/usr/bin/env bash
# Fuzzing (issue #16): the scenario loader, the mesh loader, the measurement loader and the
# checkpoint reader (a --from continuation), each with libFuzzer (clang, ASan + UBSan) for a fixed
# time from its corpus. The corpus kept in the repo (tests/fuzz/corpus/TARGET) grows by what a run
# finds that reaches new code (libFuzzer's -merge); a crash, leak, UB report, timeout or
# out-of-memory input is kept in bench_out/fuzz/TARGET/ and fails the script.
# Usage: bench/fuzz.sh [SECONDS_PER_TARGET] [TARGET...]   (default 600 s; all four targets)
# Prints per target: seconds, inputs executed, corpus size, findings; appends them to
# bench_out/fuzz/history.tsv (the README's totals are summed from it).
set -euo pipefail
cd "$(dirname "$0")/.."
SECONDS_EACH=${1:-600}
shift || true
TARGETS=("$@")
[ ${#TARGETS[@]} -gt 0 ] || TARGETS=(scenario mesh measurements checkpoint)
command -v clang++ >/dev/null || { echo "fuzz: clang++ missing (apt-get install clang; scripts/install-deps.sh does)"; exit 1; }

cmake --preset fuzz > /dev/null
cmake --build --preset fuzz > bench_out.fuzz-build.log 2>&1 || { tail -30 bench_out.fuzz-build.log; exit 1; }
rm -f bench_out.fuzz-build.log
mkdir -p bench_out/fuzz
out=$(cd bench_out/fuzz && pwd)

# Seeds: the valid and bad inputs the tests already hold, and real checkpoints (made here, as
# the format is whatever this build writes; not kept in the repo at 300 KB each).
seeds() {
  local t=$1 dir=$out/$t/seeds
  rm -rf "$dir" && mkdir -p "$dir"
  case $t in
    scenario) cp tests/bad_inputs/*.toml examples/*.toml "$dir"/ ; rm -f "$dir"/meas_*.toml "$dir"/measurements_seed.toml ;;
    mesh)
      # libFuzzer's input: one byte for the format, then the file (fuzz_mesh.cpp).
      local k=0
      for f in tests/bad_inputs/*.obj tests/bad_inputs/*.stl; do
        case $f in *.stl) b='\x00' ;; *.obj) b='\x01' ;; esac
        { printf "$b"; cat "$f"; } > "$dir/seed$k"; k=$((k + 1))
      done
      ./build-fuzz/app/dibble mesh export tests/bad_inputs/base.toml --out "$out/$t/export" > /dev/null
      for f in "$out/$t/export"/*; do { printf '\x00'; cat "$f"; } > "$dir/seed$k"; k=$((k + 1)); done ;;
    measurements) cp tests/bad_inputs/meas_*.toml examples/measurements_seed.toml examples/loop/field_measurements.toml "$dir"/ ;;
    checkpoint)
      ./build-fuzz/app/dibble run tests/bad_inputs/base.toml --out "$out/$t/run" > /dev/null
      cp "$out/$t/run/checkpoint.h5" "$dir/base-checkpoint" ;;
  esac
}

printf 'target\tseconds\texecuted\tcorpus\tfindings\n'
for t in "${TARGETS[@]}"; do
  bin=./build-fuzz/tests/fuzz/fuzz_$t
  [ -x "$bin" ] || { echo "fuzz: no target $t (scenario, mesh, measurements, checkpoint)"; exit 1; }
  seeds "$t"
  corpus=tests/fuzz/corpus/$t
  mkdir -p "$corpus" "$out/$t/new"
  rm -f "$out/$t"/crash-* "$out/$t"/leak-* "$out/$t"/timeout-* "$out/$t"/oom-*
  log=$out/$t/fuzz.log
  # -rss_limit_mb: the loaders' memory estimates must refuse what would not fit, well under it;
  # -timeout: any one input over 120 s is a hang. (A procedural mesh at the 2e6-triangle cap is
  # built in 7 s in Release, about 30x that under ASan + UBSan: a 20 s limit flagged such allowed
  # meshes as hangs.)
  set +e
  LSAN_OPTIONS=suppressions=$PWD/tests/sanitizers/lsan.supp "$bin" "$out/$t/new" "$corpus" "$out/$t/seeds" -max_total_time="$SECONDS_EACH" -timeout=120 -rss_limit_mb=3000 \
    -max_len=$([ "$t" = checkpoint ] && echo 400000 || echo 16384) -print_final_stats=1 \
    -artifact_prefix="$out/$t/" > "$log" 2>&1
  rc=$?
  set -e
  executed=$(grep -o 'stat::number_of_executed_units: [0-9]*' "$log" | awk '{print $2}' | tail -1)
  findings=$(find "$out/$t" -maxdepth 1 -name 'crash-*' -o -maxdepth 1 -name 'leak-*' -o -maxdepth 1 -name 'timeout-*' -o -maxdepth 1 -name 'oom-*' | wc -l)
  # Keep what reached new code (small inputs only: checkpoints are regenerated as seeds).
  if [ "$t" != checkpoint ]; then
    LSAN_OPTIONS=suppressions=$PWD/tests/sanitizers/lsan.supp "$bin" -merge=1 "$corpus" "$out/$t/new" > "$out/$t/merge.log" 2>&1 || true
  fi
  n=$(find "$corpus" -type f | wc -l)
  printf '%s\t%s\t%s\t%s\t%s\n' "$t" "$SECONDS_EACH" "${executed:-0}" "$n" "$findings"
  printf '%s\t%s\t%s\t%s\t%s\t%s\n' "$(date -u +%F)" "$t" "$SECONDS_EACH" "${executed:-0}" "$n" "$findings" >> "$out/history.tsv"
  if [ "$rc" -ne 0 ] || [ "$findings" -gt 0 ]; then
    echo "fuzz: $t found a problem (exit $rc); the input and the report: $out/$t/ and $log"
    grep -m5 -E 'ERROR|runtime error|SUMMARY' "$log" || true
    failed=1
  fi
done
exit ${failed:-0}
