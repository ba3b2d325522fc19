#!/usr/bin/env bash
# The particles' storage order side by side (issue #17, goal 4): the scaling case of
# bench/scaling.sh (examples/bench_bed.toml widened in x and y) with the cells in the x-fastest
# order (the default) and in the others DIBBLE_CELL_ORDER names (morton; tiles:T, tile columns of
# T x T cells), one binary, alternating runs, medians, on one thread unless THREADS says otherwise.
# Prints each run, the medians in ns per particle-step and their ratio to x-fastest, and the final
# state of each order (bed top, kinetic energy).
# Usage: bash bench/cell_order.sh [SCALE...]   (default 3.16228 10: 1.06e5 and 1.05e6 particles;
#        REPEAT=n runs of each (default 3), WARM/MEAS steps (default 1500/1000), THREADS (default 1),
#        ORDERS="linear morton tiles:16" the orders (default "linear morton"; linear first))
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
read -r -a ORDER_LIST <<< "${ORDERS:-linear morton}"
[ "${ORDER_LIST[0]}" = linear ] || { echo "cell_order.sh: ORDERS must start with linear (the reference), got '${ORDERS}'" >&2; exit 1; }
for s in "${SCALES[@]}"; do
  scaled_bed_sets "$s"
  declare -A rates=()
  for rep in $(seq "$REPEAT"); do
    for order in "${ORDER_LIST[@]}"; do
      out=$(DIBBLE_CELL_ORDER=$order OMP_NUM_THREADS=$T "$DIBBLE" bench builtin:bench_bed --threads "$T" --warmup "$WARM" \
            --steps "$MEAS" "${sets[@]}")
      rate=$(echo "$out" | awk '/^particle-steps/ {print $2}')
      state=$(echo "$out" | grep -m1 -iE "bed top|kinetic" || true)
      n=$(echo "$out" | awk '/^particles/ {print $2}')
      echo "x$s ($n particles), $order, run $rep: $rate particle-steps/s; $state"
      rates[$order]="${rates[$order]:-} $rate"
    done
  done
  args=()
  for order in "${ORDER_LIST[@]}"; do args+=("$order=${rates[$order]}"); done
  /usr/bin/python3 - "$s" "${args[@]}" <<'PY'
import statistics, sys
s = sys.argv[1]
med = {}
for a in sys.argv[2:]:
    name, runs = a.split("=", 1)
    med[name] = (statistics.median(float(x) for x in runs.split()), len(runs.split()))
ref = med["linear"][0]
print(f"x{s}: " + "; ".join(f"{name} {1e9 / m:.1f} ns per particle-step (median of {k}, speed {m / ref:.3f} of x-fastest)"
                             for name, (m, k) in med.items()))
PY
  unset rates
done
