#!/usr/bin/env bash
# Scaling with problem size (issue #17, goal 4): the settled-bed case (examples/bench_bed.toml)
# widened in x and y by sqrt(10) and 10, so 1.0e4, 1.06e5 and 1.05e6 particles of the same lattice
# in the same column height: every particle sees the same history, so the cost per particle-step
# and the memory per particle should not grow with the size. For each size and thread count:
# particle-steps per second (cost per particle-step in ns), peak resident memory per particle, the
# neighbour list's pairs per touching contact and bytes per pair. Writes bench_out/scaling.csv and
# docs/img/scaling.png (python3-matplotlib). This machine's speed comes and goes (shared cores):
# each size runs REPEAT times (default 3), the thread counts alternating, and the table gives the
# median rate of each (all runs in bench_out/scaling_runs.txt).
# Usage: bench/scaling.sh [WARMUP MEASURED] [THREADS...]   (default 1500 1000, threads 1 2; REPEAT=n)
set -euo pipefail
cd "$(dirname "$0")/.."
source bench/scaled_bed.sh
WARM=${1:-1500}
MEAS=${2:-1000}
shift $(( $# >= 2 ? 2 : $# ))
THREADS=("$@")
[ ${#THREADS[@]} -gt 0 ] || THREADS=(1 2)
DIBBLE=./build/app/dibble
[ -x "$DIBBLE" ] || { echo "build dibble first (bash scripts/build.sh)"; exit 1; }
mkdir -p bench_out
csv=bench_out/scaling.csv
REPEAT=${REPEAT:-3}
runs=bench_out/scaling_runs.txt
: > "$runs"
echo "scale,particles,threads,warmup,steps,wall_s,particle_steps_per_s,ns_per_particle_step,peak_rss_mib,bytes_per_particle,pairs,touching,coordination,bytes_per_pair,pairs_per_contact,all_rates" > "$csv.partial"
for s in 1 3.16228 10; do
  scaled_bed_sets "$s"
  declare -A best=()
  for rep in $(seq "$REPEAT"); do
    for t in "${THREADS[@]}"; do
      out=$(OMP_NUM_THREADS=$t "$DIBBLE" bench builtin:bench_bed --threads "$t" --warmup "$WARM" --steps "$MEAS" "${sets[@]}")
      echo "$out" | sed "s/^/[x$s, $t thread(s), run $rep] /" | tee -a "$runs"
      rate=$(echo "$out" | awk '/^particle-steps/ {print $2}')
      best[$t]="${best[$t]:-} $rate"
      echo "$out" > "bench_out/scaling_x${s}_t${t}_r${rep}.txt"
    done
  done
  for t in "${THREADS[@]}"; do
    med=$(printf "%s\n" ${best[$t]} | sort -g | awk '{a[NR] = $1} END {print a[int((NR + 1) / 2)]}')
    # the run whose rate is the median gives the row
    for rep in $(seq "$REPEAT"); do
      f="bench_out/scaling_x${s}_t${t}_r${rep}.txt"
      [ "$(awk '/^particle-steps/ {print $2}' "$f")" = "$med" ] && { row=$f; break; }
    done
    awk -v s="$s" -v t="$t" -v w="$WARM" -v m="$MEAS" -v all="$(echo ${best[$t]})" '
      /^particles/ {n = $2; wall = $9}
      /^particle-steps/ {rate = $2}
      /coordination/ {for (i = 1; i <= NF; i++) if ($i == "coordination") coord = $(i + 1)}
      /^memory/ {rss = $4; bpp = substr($6, 2); pairs = $12; touching = $14;
                 for (i = 1; i <= NF; i++) if ($i == "per" && $(i + 1) == "pair") bpair = $(i - 2)}
      END {ratio = touching > 0 ? pairs / touching : 0
           printf "%s,%d,%d,%d,%d,%s,%s,%.2f,%s,%s,%s,%s,%s,%s,%.3g,%s\n", s, n, t, w, m, wall, rate, 1e9 / rate,
           rss, bpp, pairs, touching, coord, bpair, ratio, all}' "$row" >> "$csv.partial"
    rm -f bench_out/scaling_x${s}_t${t}_r*.txt
  done
  unset best
done
mv "$csv.partial" "$csv"
echo
column -s, -t "$csv"
/usr/bin/python3 bench/plot_scaling.py "$csv" docs/img/scaling.png
