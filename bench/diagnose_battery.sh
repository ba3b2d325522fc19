#!/usr/bin/env bash
# The DEM twin battery of issue #21 (a benchmark, not a CI test; its results are in docs/loop.md):
# measurements made by the model with a hidden difference, each with its own nuisance packing
# (the soil a wider size distribution, another packing seed) and its own instrument noise seed, on
# the template's three tests (plate penetration, blade draft, planting), then `dibble diagnose`
# (all 15 candidates)
# from the baseline model and `dibble compare` of what it proposes:
#   - 10 negative controls (nothing hidden, distinct noise and nuisance seeds): false alarms counted;
#   - hidden soil cohesion (sjkr), soil-steel adhesion (dmt), soil plasticity (hysteresis),
#     soil-soil and soil-steel friction changes, jaw hinge friction, all off the probe nodes;
#   - effects outside the candidate list (the soil 30 % denser; a wider size distribution);
#   - two at once (cohesion and hinge friction).
# Every case shares one work folder: the baseline's runs are made once. Resumable (rerun: finished
# runs are reused). Measured: 4006 s on 2 cores, reusing an earlier pass's probe runs for 12 of the 19
# cases (from nothing, about 2 h). Writes OUT/battery.md.
#   bash bench/diagnose_battery.sh [OUT] [JOBS]
set -euo pipefail
cd "$(dirname "$0")/.."
OUT=${1:-bench_out/battery}
JOBS=${2:-2}
DIBBLE=${DIBBLE:-$PWD/build/app/dibble}
mkdir -p "$OUT"
OUT=$(cd "$OUT" && pwd)
# The nuisance of every case: another packing (its own seed). The "wider" case adds a systematic
# one no candidate is: every test's soil a wider size distribution (+-12 % instead of +-10 %).
fine() { echo "\"factories.soil.seed=$1\"${WIDE:+, \"factories.soil.radius_min=0.00088\", \"factories.soil.radius_max=0.00112\"}"; }
coarse() { echo "\"factories.soil.seed=$1\"${WIDE:+, \"factories.soil.radius_min=0.0044\", \"factories.soil.radius_max=0.0056\"}"; }
# truth NAME SEED SETS PLANTING_SETS
truth() {
  local p=""; [ -n "$4" ] && p="$4, "
  cat > "$OUT/$1.truth.toml" <<TOML
name = "truth-$1"
sets = [$3]
[by_type]
penetration = [$(fine "$2")]
blade = [$(fine "$2")]
planting = [$p$(coarse "$2")]
TOML
}
SJKR="'pairs.soil-soil.extras=[\"sjkr\"]', \"pairs.soil-soil.cohesion_energy_density=3.3e4\""
HINGE="'mechanism.effects=[\"jaw_hinge_friction\"]', \"mechanism.hinge_friction=0.35\""
cases=()
for k in $(seq 1 10); do truth "none$k" $((200 + k)) "" ""; cases+=("none$k|none|$((200 + k))"); done
truth cohesion 301 "$SJKR" "";                                                            cases+=("cohesion|sjkr on soil-soil = 3.3e4|301")
truth adhesion 302 "'pairs.soil-steel.extras=[\"dmt\"]', \"pairs.soil-steel.adhesion_work=0.6\"" ""; cases+=("adhesion|dmt on soil-steel = 0.6|302")
truth plastic 303 "'pairs.soil-soil.extras=[\"hysteresis\"]', \"pairs.soil-soil.plasticity_ratio=0.3\"" ""; cases+=("plastic|hysteresis on soil-soil = 0.3|303")
truth friction 304 "\"pairs.soil-soil.friction=0.51\"" "";                                cases+=("friction|friction of soil-soil = 0.51 (model 0.4)|304")
truth steel 308 "\"pairs.soil-steel.friction=0.65\"" "";                                  cases+=("steel|friction of soil-steel = 0.65 (model 0.85)|308")
WIDE=1 truth wider 309 "" "";                                                              cases+=("wider|outside: size distribution +-12 % (model +-10 %)|309")
truth hinge 305 "" "$HINGE";                                                              cases+=("hinge|jaw_hinge_friction = 0.35|305")
truth denser 306 "\"materials.soil.density=1888\"" "";                                    cases+=("denser|outside: soil density x 1.3|306")
truth two 307 "$SJKR" "$HINGE";                                                            cases+=("two|sjkr on soil-soil = 3.3e4 + jaw_hinge_friction = 0.35|307")
report="$OUT/battery.md"
{
  echo "| case | hidden | selected (in order) | values [95 % interval] | verdict | compare chi2/n baseline -> proposed |"
  echo "|---|---|---|---|---|---|"
} > "$report.partial"
start=$(date +%s)
for c in "${cases[@]}"; do
  IFS='|' read -r name hidden seed <<< "$c"
  meas="$OUT/$name.meas.toml"
  [ -f "$meas" ] || "$DIBBLE" synthesize examples/loop/template.toml --model "$OUT/$name.truth.toml" --write "$meas" --out "$OUT/truth" \
    --jobs "$JOBS" --noise-seed "$seed" > "$OUT/$name.synth.log" 2>&1
  if [ ! -f "$OUT/$name/diagnosis.txt" ]; then
    "$DIBBLE" diagnose "$meas" --out "$OUT/work" --jobs "$JOBS" --name "found-$name" > "$OUT/$name.diag.log" 2>&1
    rm -rf "$OUT/$name"; mv "$OUT/work/diagnose-baseline" "$OUT/$name"
  fi
  "$DIBBLE" compare "$meas" --out "$OUT/work" --jobs "$JOBS" > "$OUT/$name.cmp.log" 2>&1
  before=$(grep -o 'chi2/n = [0-9.e+-]*' "$OUT/work/compare-baseline/compare.txt" | head -1 | cut -d' ' -f3)
  after="-"
  if [ -f "$OUT/$name/next_model.toml" ]; then
    "$DIBBLE" compare "$meas" --model "$OUT/$name/next_model.toml" --out "$OUT/work" --jobs "$JOBS" > "$OUT/$name.cmp2.log" 2>&1
    after=$(grep -o 'chi2/n = [0-9.e+-]*' "$OUT/work/compare-found-$name/compare.txt" | head -1 | cut -d' ' -f3)
  fi
  /usr/bin/python3 - "$OUT/$name" "$name" "$hidden" "$before" "$after" >> "$report.partial" <<'PY'
import csv, sys
d, name, hidden, before, after = sys.argv[1:]
rows = sorted([r for r in csv.DictReader(open(d + "/diagnosis.csv")) if r["selected"] == "1"], key=lambda r: int(r["step"]))
def label(r):
    return (r["parameter"] + " of " + r["pair"]) if r["kind"] == "parameter" else (r["effect"] + (" (mechanism)" if r["kind"] == "mechanism" else " on " + r["pair"]))
sel = ", ".join(label(r) for r in rows) or "nothing"
vals = "; ".join(f"{float(r['value']):.3g} [{float(r['lower']):.3g}, {float(r['upper']):.3g}]" for r in rows) or "-"
verdict = open(d + "/diagnosis.txt").read().strip().split("\n")[-1].split(":")[0]
print(f"| {name} | {hidden} | {sel} | {vals} | {verdict} | {before} -> {after} |")
PY
  echo "$name done ($(( $(date +%s) - start )) s so far)"
done
mv "$report.partial" "$report"
alarms=$(grep -c '^| none[0-9]* |.*| EXPLAINED\|^| none[0-9]* |.*| PARTIAL' "$report" || true)
echo "negative controls with a selection (false alarms): $alarms of 10" >> "$report"
echo "wall time: $(( $(date +%s) - start )) s with $JOBS jobs" >> "$report"
cat "$report"
