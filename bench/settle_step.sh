#!/usr/bin/env bash
# The settling step (time.settle_dt, issue #17 goal 3): the seed-scale bin (examples/planting_seed.toml)
# filled and settled to t = 4.89 s (just before its bonds form) with its own dt = 2.4e-5 s throughout
# and with time.settle_dt = SETTLE_DT (default 4.8e-5 s, twice dt; 9.6e-5 s is 28 % of the Rayleigh
# time, the seed's own step), for several packings (factory seeds). The larger step gives another packing, so the question is statistical:
# is the difference between the two steps' settled beds within the packing-to-packing scatter?
# Prints per run the bed's mean particle height, top, coordination number, kinetic energy and wall
# time, then the means, the standard deviations and the difference in units of its standard error.
# Resumable: a finished run (its log has "run finished") is not run again.
# Usage: [SETTLE_DT=4.8e-5] bash bench/settle_step.sh [OUT] [SEEDS...]
#        (default bench_out/settle_step, seeds 2021 2022 2023; the dt runs are shared by every SETTLE_DT)
set -euo pipefail
cd "$(dirname "$0")/.."
D=${DIBBLE:-build/app/dibble}
OUT=${1:-bench_out/settle_step}
shift || true
SEEDS=${*:-2021 2022 2023}
SDT=${SETTLE_DT:-4.8e-5}
S=examples/planting_seed.toml
mkdir -p "$OUT"
for seed in $SEEDS; do
  for v in dt "settle-$SDT"; do
    log="$OUT/$v-$seed.log"
    grep -q "^run finished" "$log" 2>/dev/null && continue
    extra=()
    [ "$v" = dt ] || extra=(--set time.settle_dt="$SDT" --set time.settle_until=4.89)
    echo "running $v, seed $seed ..."
    "$D" run $S --threads "${THREADS:-2}" --set run.end_time=4.89 --set run.frame_interval=0 \
      --set factories.soil.seed="$seed" --set run.progress_interval=30 "${extra[@]}" --out "$OUT/$v-$seed" > "$log" 2>&1
  done
done
/usr/bin/python3 - "$OUT" "$SDT" $SEEDS <<'PY'
import math, re, sys
out, sdt, seeds = sys.argv[1], sys.argv[2], sys.argv[3:]
def stats(path):
    t = open(path).read()
    g = lambda rx: float(re.search(rx, t).group(1))
    return dict(mean_z=g(r"bed \(bed\): top \[m\] = \S+, mean z \[m\] = (\S+)"), top=g(r"bed \(bed\): top \[m\] = ([^,]+)"),
                coord=g(r"coordination number: ([^;]+);"), ke=g(r"kinetic energy: (\S+) J"),
                wall=g(r"steps \((\S+) s wall"), steps=g(r"after (\d+) steps"),
                omega=g(r"largest contact omega_max dt \(Gershgorin, every 500 steps\): (\S+)"))
rows = {v: [stats(f"{out}/{v}-{s}.log") for s in seeds] for v in ("dt", "settle-" + sdt)}
print(f"{'run':>20} {'mean z [mm]':>12} {'top [mm]':>9} {'coordination':>13} {'kinetic [J]':>12} {'steps':>7} {'wall [s]':>9}")
for v in rows:
    for s, r in zip(seeds, rows[v]):
        print(f"{v + ' ' + s:>20} {1e3 * r['mean_z']:12.3f} {1e3 * r['top']:9.2f} {r['coord']:13.3f} {r['ke']:12.3e} "
              f"{r['steps']:7.0f} {r['wall']:9.1f}")
def ms(x):
    m = sum(x) / len(x)
    return m, (math.sqrt(sum((a - m) ** 2 for a in x) / (len(x) - 1)) if len(x) > 1 else float("nan"))
for key, scale, unit in (("mean_z", 1e3, "mm"), ("coord", 1, "-")):
    (ma, sa), (mb, sb) = ms([r[key] * scale for r in rows["dt"]]), ms([r[key] * scale for r in rows["settle-" + sdt]])
    se = math.sqrt((sa ** 2 + sb ** 2) / len(seeds))
    print(f"{key}: dt {ma:.4f} +- {sa:.4f} {unit}, settle_dt {sdt} s {mb:.4f} +- {sb:.4f} {unit} (packing scatter, sd); "
          f"difference {mb - ma:+.4f} {unit} = {(mb - ma) / se:+.2f} standard errors")
wa, wb = sum(r["wall"] for r in rows["dt"]), sum(r["wall"] for r in rows["settle-" + sdt])
print(f"wall time to t = 4.89 s: dt {wa / len(seeds):.0f} s, settle_dt {wb / len(seeds):.0f} s per run ({wa / wb:.2f}x)")
print("largest contact omega_max dt:", ", ".join(f"{v} {max(r['omega'] for r in rows[v]):.2f}" for v in rows))
PY
