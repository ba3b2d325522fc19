#!/usr/bin/env bash
# Benchmark of issue #8: a diagnosis over the shipped data (examples/loop/field_measurements.toml:
# penetration, blade and planting tests) from nothing (fresh folder): the baseline's beds, two
# replicate packings per test, and two perturbation runs per candidate effect, as parallel
# processes. Prints the wall time and the runs it made. Run after building:
#   bash bench/diagnose.sh [JOBS]        (default 2 jobs = the 2 cores here)
set -euo pipefail
cd "$(dirname "$0")/.."
JOBS=${1:-2}
OUT=bench_out/diagnose
rm -rf "$OUT"
start=$(date +%s.%N)
./build/app/dibble diagnose examples/loop/field_measurements.toml --out "$OUT" --jobs "$JOBS" > "$OUT.log" 2>&1 || { tail "$OUT.log"; exit 1; }
end=$(date +%s.%N)
runs=$(find "$OUT" -name done | wc -l)
awk -v s="$start" -v e="$end" -v j="$JOBS" -v r="$runs" \
  'BEGIN { printf "diagnosis of examples/loop/field_measurements.toml: %.0f s wall with %d jobs, %d runs (%.1f s per run per job)\n", e - s, j, r, (e - s) * j / r }'
tail -1 "$OUT/diagnose-baseline/diagnosis.txt"
