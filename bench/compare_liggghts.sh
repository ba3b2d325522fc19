#!/usr/bin/env bash
# Side-by-side benchmark: dibble vs LIGGGHTS 3.8 on the settled-bed case (issue #2, section 8),
# at 1 and 2 threads (dibble, OpenMP) / ranks (LIGGGHTS, MPI), in one run on this machine.
# Prints particle-steps per second, their ratio, and each code's final bed height and kinetic energy.
# This machine's speed comes and goes (shared cores): each code runs REPEAT times (default 3),
# alternating with the other, and the table gives each code's median rate; the ratio is of medians.
# Usage: bench/compare_liggghts.sh [--mesh] [WARMUP MEASURED]   (default 4000 10000; REPEAT=n, DIBBLE=binary in the environment)
#   --mesh: the same bed inside an open-top box mesh of 2,496 triangles (issue #3): dibble's mesh
#           walls vs LIGGGHTS fix mesh/surface + wall/gran on the same STL, which dibble exports.
#   --dense: the dense polydisperse case (issue #17; examples/bench_dense.toml, default 10000 5000):
#           8,550 spheres of radii 0.75-1.25 mm collapse from a lattice into a random bed, then a
#           cylinder punch (a mesh) presses in; LIGGGHTS reads the same particles (a data file from
#           dibble's frame at t = 0) and the same punch STL.
set -euo pipefail
cd "$(dirname "$0")/.."
CASE=planar
if [ "${1:-}" = "--mesh" ]; then CASE=mesh; shift; fi
if [ "${1:-}" = "--dense" ]; then CASE=dense; shift; fi
# dense: the punch's motion table fixes the warm-up and the measured steps.
if [ "$CASE" = dense ]; then WARM=10000; MEAS=5000; else WARM=${1:-4000}; MEAS=${2:-10000}; fi
REPEAT=${REPEAT:-3}
DIBBLE=${DIBBLE:-./build/app/dibble}  # another binary for an A/B: DIBBLE=path
[ -x "$DIBBLE" ] || { echo "compare_liggghts.sh: DIBBLE=$DIBBLE is not an executable (build dibble first: bash scripts/build.sh, or set DIBBLE to a dibble binary)" >&2; exit 1; }
command -v liggghts >/dev/null || { echo "liggghts missing: bash scripts/install-deps.sh"; exit 1; }
work=$(mktemp -d)
N=10115
if [ "$CASE" = mesh ]; then
  SCEN=examples/bench_bed_mesh.toml
  LIN=bench/liggghts/in.bench_bed_mesh
  "$DIBBLE" mesh export "$SCEN" --out "$work" > /dev/null   # writes $work/box.stl
  LVARS=(-var meshfile "$work/box.stl")
elif [ "$CASE" = dense ]; then
  SCEN=examples/bench_dense.toml
  LIN=bench/liggghts/in.bench_dense
  "$DIBBLE" mesh export "$SCEN" --out "$work" > /dev/null   # writes $work/punch.stl
  # The particles at t = 0 (the random fill) as LIGGGHTS' data file.
  "$DIBBLE" run "$SCEN" --set run.end_time=0 --set run.frame_interval=1 --out "$work/t0" > /dev/null
  /usr/bin/python3 bench/liggghts/h5_to_data.py "$work/t0/results.h5" "$work/bed.data" 1452 \
      -0.021 0.021 -0.021 0.021 -0.001 0.14 > /dev/null
  N=$(grep -m1 ' atoms$' "$work/bed.data" | awk '{print $1}')
  LVARS=(-var meshfile "$work/punch.stl" -var datafile "$work/bed.data")
else
  SCEN=builtin:bench_bed
  LIN=bench/liggghts/in.bench_bed
  LVARS=()
fi
echo "case: $CASE"
echo "| code | threads/ranks | particle-steps/s | per core | bed top [mm] | kinetic energy [J] |"
echo "|---|---|---|---|---|---|"
declare -A rate
median() { printf "%s\n" "$@" | sort -g | awk '{a[NR]=$1} END {print a[int((NR+1)/2)]}'; }
for n in 1 2; do
  dr=(); lr=()
  for rep in $(seq "$REPEAT"); do
    OMP_NUM_THREADS=$n "$DIBBLE" bench "$SCEN" --threads "$n" --warmup "$WARM" --steps "$MEAS" > "$work/d$n.txt"
    dr+=("$(awk '/^particle-steps\/s/ {print $2}' "$work/d$n.txt")")
    (cd "$work" && mpirun --allow-run-as-root --oversubscribe -np "$n" liggghts -in "$OLDPWD/$LIN" \
        -var nwarm "$WARM" -var nmeasure "$MEAS" ${LVARS[@]+"${LVARS[@]}"} -log "$work/l$n.log" > /dev/null 2>&1)
    loop=$(grep "^Loop time" "$work/l$n.log" | tail -1 | awk '{print $4}')
    lr+=("$(awk -v n="$N" -v m="$MEAS" -v t="$loop" 'BEGIN {print n * m / t}')")
  done
  echo "runs at $n: dibble ${dr[*]}; LIGGGHTS ${lr[*]}" >> "$work/runs.txt"
  r=$(median "${dr[@]}")
  top=$(awk '/bed top/ {for (i=1;i<=NF;i++) if ($i=="top") print $(i+1)*1000}' "$work/d$n.txt")
  coord=$(awk '/coordination/ {for (i=1;i<=NF;i++) if ($i=="coordination") print $(i+1)}' "$work/d$n.txt")
  echo "dibble at $n: coordination $coord at the end" >> "$work/runs.txt"
  ke=$(awk '/kinetic energy/ {for (i=1;i<=NF;i++) if ($i=="energy") print $(i+1)}' "$work/d$n.txt")
  rate[d$n]=$r
  printf "| dibble | %d | %.4g | %.4g | %.4f | %.4g |\n" "$n" "$r" "$(awk -v a="$r" -v b="$n" 'BEGIN {print a / b}')" "$top" "$ke"
  last=$(awk '/^ *Step/ {getline; row=$0} /^ *[0-9]+ +[0-9]+ / {row=$0} END {print row}' "$work/l$n.log")
  lke=$(echo "$last" | awk '{print $3 + $4}')
  ltop=$(echo "$last" | awk '{print $5 * 1000}')
  l=$(median "${lr[@]}")
  rate[l$n]=$l
  printf "| LIGGGHTS 3.8 | %d | %.4g | %.4g | %.4f | %.4g |\n" "$n" "$l" "$(awk -v a="$l" -v b="$n" 'BEGIN {print a / b}')" "$ltop" "$lke"
done
echo
cat "$work/runs.txt"
for n in 1 2; do
  printf "ratio dibble / LIGGGHTS at %d: %.2f\n" "$n" "$(awk -v a="${rate[d$n]}" -v b="${rate[l$n]}" 'BEGIN {print a / b}')"
done
rm -rf "$work"
