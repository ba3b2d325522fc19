#!/usr/bin/env bash
# Cost of the seed-scale planting run (examples/planting_seed.toml): 0.1 s of planting with the
# jaws in the soil (t = 5.5 ... 5.6 s, from a checkpoint), at 1 and at 2 threads, one after the other
# in one run; prints wall time and particle-steps per second of each, their ratio, and the estimate
# for the whole 0-8 s run. Makes the checkpoints it needs once (the settled soil at 5 s, about
# 15 min on 2 threads; then 5.5 s).
# Usage: bash bench/planting_seed.sh [OUT]   (DIBBLE=path/to/dibble to use another build)
set -euo pipefail
cd "$(dirname "$0")/.."
D=${DIBBLE:-build/app/dibble}
OUT=${1:-bench_out/planting_seed}
S=examples/planting_seed.toml
mkdir -p "$OUT"
if [ ! -f "$OUT/soil/checkpoint_5.h5" ]; then
  "$D" run $S --threads 2 --set run.end_time=5.001 --set run.checkpoint_end=false --out "$OUT/soil" > "$OUT/soil.log"
fi
if [ ! -f "$OUT/in_soil/checkpoint_5.5.h5" ]; then
  "$D" run $S --from "$OUT/soil/checkpoint_5.h5" --threads 2 --set run.end_time=5.501 --set run.checkpoint_at=5.5 \
    --set run.checkpoint_end=false --out "$OUT/in_soil" > "$OUT/in_soil.log"
fi
declare -A rate
for t in 1 2; do
  "$D" run $S --from "$OUT/in_soil/checkpoint_5.5.h5" --threads $t --set run.end_time=5.6 --set run.checkpoint_end=false \
    --set run.progress_interval=0 --out "$OUT/t$t" > "$OUT/t$t.log"
  line=$(grep -m1 "^run finished" "$OUT/t$t.log")
  echo "threads $t: $line"
  rate[$t]=$(echo "$line" | sed -E 's/.* ([0-9.e+]+) particle-steps\/s.*/\1/')
done
python3 - "${rate[1]}" "${rate[2]}" <<'PY'
import sys
r1, r2 = float(sys.argv[1]), float(sys.argv[2])
steps, n = 333333, 14846
print(f"particle-steps/s: 1 thread {r1:.3e}, 2 threads {r2:.3e}; speed-up {r2 / r1:.2f}")
print(f"whole 0-8 s run ({steps} steps x {n} particles) at these rates: {steps * n / r1 / 60:.0f} min on 1 thread, "
      f"{steps * n / r2 / 60:.0f} min on 2")
PY
