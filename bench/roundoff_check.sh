#!/usr/bin/env bash
# The statistical check of a change that moves round-off (issue #17): the same scenario run by two
# binaries (A, the code before; B, after) for several packings (factory seeds), on the same thread
# count. A change in the order of a sum gives a run other bits, and a granular flow amplifies them
# until the run is as different as another packing would make it; so the question is whether B's
# results are A's within the packing-to-packing scatter, metric by metric.
# Prints, for each of the planting metrics (metrics.csv), the bonds broken and the bed's
# coordination number and kinetic energy at the end: A's and B's mean and standard deviation over
# the seeds, the largest same-seed difference |B - A| against A's scatter, and the difference of the
# means in standard errors; then each binary's mean wall time per run (a load beside the runs
# slows both). Each run's own numbers stay in OUT (its log, metrics.csv). Resumable: a finished
# run (its log has "run finished") is not run again. Three seeds see a shift of about the packing
# scatter, not a small one: more seeds for a finer check.
# Usage: bash bench/roundoff_check.sh OUT BIN_A BIN_B [SEEDS...]
#        (default seeds 2021 2022 2023; SCEN=builtin:planting, THREADS=2, FACTORY=soil in the environment)
set -euo pipefail
cd "$(dirname "$0")/.."
[ $# -ge 3 ] || { sed -n 2,15p "$0"; exit 1; }
OUT=$1 A=$2 B=$3
shift 3
SEEDS=${*:-2021 2022 2023}
SCEN=${SCEN:-builtin:planting}
T=${THREADS:-2}
[ $(wc -w <<< "$SEEDS") -ge 2 ] || { echo "roundoff_check.sh: at least two seeds are needed for a scatter, got '$SEEDS'" >&2; exit 1; }
for b in "$A" "$B"; do [ -x "$b" ] && [ -f "$b" ] || { echo "roundoff_check.sh: $b is not an executable binary" >&2; exit 1; }; done
mkdir -p "$OUT"
for seed in $SEEDS; do
  for v in A B; do
    bin=$A
    [ $v = B ] && bin=$B
    log="$OUT/$v-$seed.log"
    grep -q "^run finished" "$log" 2>/dev/null && continue
    echo "running $v ($bin), seed $seed, $T threads ..."
    "$bin" run "$SCEN" --threads "$T" --set factories.${FACTORY:-soil}.seed="$seed" --set run.progress_interval=0 \
      --out "$OUT/$v-$seed" > "$log" 2>&1
  done
done
for seed in $SEEDS; do
  for v in A B; do
    grep -q "^run finished" "$OUT/$v-$seed.log" || { echo "roundoff_check.sh: the run $OUT/$v-$seed did not finish; see $OUT/$v-$seed.log" >&2; exit 1; }
  done
done
/usr/bin/python3 - "$OUT" $SEEDS <<'PY'
import csv, math, re, sys
out, seeds = sys.argv[1], sys.argv[2:]
def run(v, s):
    t = open(f"{out}/{v}-{s}.log").read()
    g = lambda rx: float(re.search(rx, t).group(1))
    r = {"bonds_broken": g(r"bonds: \d+ formed, \d+ intact, (\d+) broken"), "coordination": g(r"coordination number: ([^;]+);"),
         "kinetic_energy": g(r"kinetic energy: (\S+) J"), "wall": g(r"steps \((\S+) s wall")}
    try:
        for row in csv.DictReader(open(f"{out}/{v}-{s}/metrics.csv")):
            r[row["name"]] = float(row["value"])
    except FileNotFoundError:
        pass
    return r
rows = {v: [run(v, s) for s in seeds] for v in "AB"}
keys = [k for k in rows["A"][0] if k != "wall" and all(k in r and math.isfinite(r[k]) for r in rows["A"] + rows["B"])]
def ms(x):
    m = sum(x) / len(x)
    return m, (math.sqrt(sum((a - m) ** 2 for a in x) / (len(x) - 1)) if len(x) > 1 else float("nan"))
print(f"{'metric':>26} {'A mean':>12} {'A sd':>10} {'B mean':>12} {'B sd':>10} {'max|B-A| same seed':>19} {'/ A sd':>7} {'means, SE':>10}")
worst = 0.0
for k in keys:
    a, b = [r[k] for r in rows["A"]], [r[k] for r in rows["B"]]
    (ma, sa), (mb, sb) = ms(a), ms(b)
    d = max(abs(y - x) for x, y in zip(a, b))
    se = math.sqrt((sa ** 2 + sb ** 2) / len(seeds))
    z = (mb - ma) / se if se > 0 else (0.0 if mb == ma else float("inf"))
    worst = max(worst, abs(z))
    print(f"{k:>26} {ma:12.5g} {sa:10.3g} {mb:12.5g} {sb:10.3g} {d:19.3g} {d / sa if sa > 0 else float('nan'):7.2f} {z:+10.2f}")
wa, wb = (sum(r["wall"] for r in rows[v]) / len(seeds) for v in "AB")
print(f"wall per run: A {wa:.1f} s, B {wb:.1f} s (A / B {wa / wb:.3f})")
print(f"largest difference of the means: {worst:.2f} standard errors over {len(seeds)} seeds, {len(keys)} metrics")
PY
