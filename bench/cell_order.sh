#!/usr/bin/env bash
# The particles' storage order side by side (issue #17, goal 4): the scaling case of
# bench/scaling.sh (examples/bench_bed.toml widened in x and y) with the cells in the x-fastest
# order (the default) and in Morton order (DIBBLE_CELL_ORDER=morton), one binary, alternating
# runs, medians, on one thread unless THREADS says otherwise. Prints each run, the medians in ns per
# particle-step and their ratio, and the final state of both orders (bed top, kinetic energy).
# Usage: bash bench/cell_order.sh [SCALE...]   (default 3.16228 10: 1.06e5 and 1.05e6 particles;
#        REPEAT=n runs of each (default 3), WARM/MEAS steps (default 1500/1000), THREADS (default 1))
set -euo pipefail
cd "$(dirname "$0")/.."
source bench/scaled_bed.sh
DIBBLE=${DIBBLE:-./build/app/dibble}
[ -x "$DIBBLE" ] || { echo "build dibble first (bash scripts/build.sh)"; exit 1; }
SCALES=("$@")
[ ${#SCALES[@]} -gt 0 ] || SCALES=(3.16228 10)
REPEAT=${REPEAT:-3}
WARM=${WARM:-1500}
MEAS=${MEAS:-1000}
T=${THREADS:-1}
for s in "${SCALES[@]}"; do
  scaled_bed_sets "$s"
  declare -A rates=()
  for rep in $(seq "$REPEAT"); do
    for order in linear morton; do
      out=$(DIBBLE_CELL_ORDER=$order OMP_NUM_THREADS=$T "$DIBBLE" bench builtin:bench_bed --threads "$T" --warmup "$WARM" \
            --steps "$MEAS" "${sets[@]}")
      rate=$(echo "$out" | awk '/^particle-steps/ {print $2}')
      state=$(echo "$out" | grep -m1 -iE "bed top|kinetic" || true)
      n=$(echo "$out" | awk '/^particles/ {print $2}')
      echo "x$s ($n particles), $order, run $rep: $rate particle-steps/s; $state"
      rates[$order]="${rates[$order]:-} $rate"
    done
  done
  /usr/bin/python3 - "$s" "${rates[linear]}" "${rates[morton]}" <<'PY'
import statistics, sys
s, lin, mor = sys.argv[1], [float(x) for x in sys.argv[2].split()], [float(x) for x in sys.argv[3].split()]
ml, mm = statistics.median(lin), statistics.median(mor)
print(f"x{s}: x-fastest {1e9 / ml:.1f} ns per particle-step, Morton {1e9 / mm:.1f} ns (medians of {len(lin)}); "
      f"Morton / x-fastest speed {mm / ml:.3f}")
PY
  unset rates
done
