#!/usr/bin/env bash
# Cost of bonds (issue #4): the settled-bed case of bench/compare_liggghts.sh, plain and with the
# seed's "Hertz-Mindlin with bonding" formed at the end of the warm-up (t = 0.2 s, bond defaults =
# the seed's Table 1), in one run. Prints particle-steps per second of each and the cost ratio per step.
# Usage: bench/bonded_cost.sh [WARMUP MEASURED] [THREADS]   (default 4000 10000 1)
set -euo pipefail
cd "$(dirname "$0")/.."
WARM=${1:-4000}
MEAS=${2:-10000}
T=${3:-1}
DIBBLE=./build/app/dibble
[ -x "$DIBBLE" ] || { echo "build dibble first (bash scripts/build.sh)"; exit 1; }
plain=$(OMP_NUM_THREADS=$T "$DIBBLE" bench builtin:bench_bed --threads "$T" --warmup "$WARM" --steps "$MEAS")
bonded=$(OMP_NUM_THREADS=$T "$DIBBLE" bench builtin:bench_bed --threads "$T" --warmup "$WARM" --steps "$MEAS" \
  --set pairs.bed-bed.bond=parallel --set pairs.bed-bed.bond_time=0.2)
echo "$plain" | sed 's/^/plain:  /'
echo "$bonded" | sed 's/^/bonded: /'
rp=$(echo "$plain" | awk '/^particle-steps\/s/ {print $2}')
rb=$(echo "$bonded" | awk '/^particle-steps\/s/ {print $2}')
awk -v a="$rp" -v b="$rb" 'BEGIN {printf "cost per step, bonded / plain: %.2f\n", a / b}'
