#!/usr/bin/env bash
# The seed end to end (issue #19; examples/seed/README.md): the seed's Table 4/5 refit, its soil
# calibrated at the planting's 3 mm particles (fitted to its direct shear test's peaks), the loop
# asked what the repose test and the peaks together lack, its planting run with the calibrated soil compared with
# its planting results, and a report: OUT/REPORT.md with PNGs.
#
#   bash examples/seed/reproduce.sh [--quick] [OUT]
#
# --quick: cheaper tests and a small planting run (examples/seed/measurements_quick.toml), so that
# it finishes in minutes (CI runs it); default OUT: seed_out (seed_quick with --quick).
# Resumable: every run lives in OUT/loop/runs under an id naming its content, so a second call
# reuses every finished run (kill it at any time; rerun the same command). JOBS (default 2) runs
# at a time, THREADS (default 1) each; DIBBLE names the binary (default ./build/app/dibble).
set -euo pipefail
cd "$(dirname "$0")/../.."

QUICK=0
OUT=""
for a in "$@"; do
  case "$a" in
    --quick) QUICK=1 ;;
    -h | --help) sed -n '2,13p' "$0"; exit 0 ;;
    -*) echo "reproduce.sh: unknown option $a (allowed: --quick, --help)" >&2; exit 2 ;;
    *) OUT="$a" ;;
  esac
done
D=${DIBBLE:-./build/app/dibble}
[ -x "$D" ] || bash scripts/build.sh
JOBS=${JOBS:-2}
THREADS=${THREADS:-1}
HAND=examples/seed/bonded_soil.toml
if [ "$QUICK" = 1 ]; then
  M=examples/seed/measurements_quick.toml
  OUT=${OUT:-seed_quick}
  # The shear test: two of the seed's four peaks (100, 400 kPa) on the valid test, lid started early.
  SHEAR=direct-shear-100kPa,direct-shear-400kPa
  # The soil-soil friction (3 points), each the mean of 3 packings (as the seed ran its design: one
  # packing's peak scatters by 4-15 kPa, the seed's by +-2); the optimum checked by a run there and
  # corrected (at most twice) when that run misses. The bonds as hand-picked: over 5e3-1e5 Pa
  # their strengths move the peaks less than the packing scatter (docs/seed.md).
  FITS=(--fit pairs.soil-soil.friction=0.05:0.35 --replicates 3 --correct 2)
  # One candidate: the full run's answer (every effect and parameter of the library).
  DIAGNOSE=(--candidates "dmt on soil-soil")
  PLANT_DIAGNOSE=()
else
  M=examples/seed/measurements.toml
  OUT=${OUT:-seed_out}
  # The shear test: the seed's four peaks (100-400 kPa) on the valid test.
  SHEAR=direct-shear-100kPa,direct-shear-200kPa,direct-shear-300kPa,direct-shear-400kPa
  # The soil-soil friction and both bond strengths (Box-Behnken, 13 points, each the mean of 2 packings).
  FITS=(--fit pairs.soil-soil.friction=0.05:0.35 --fit pairs.soil-soil.bond_normal_strength=1e4:4e4
        --fit pairs.soil-soil.bond_shear_strength=1e4:4e4 --replicates 2 --correct 2)
  # Every candidate of the library (effects, parameters).
  DIAGNOSE=()
  # Planting probes continue from the settled, bonded bed at 5 s (--from-beds): the soil-steel
  # contact (the planter's), which the lab tests here do not see; the soil's own the lab tests fixed.
  PLANT_DIAGNOSE=(--candidates soil-steel.friction,soil-steel.rolling_friction)
fi
LAB=repose-seed,$SHEAR
W=$OUT/loop
L=$OUT/ledger
CAL=seed-bonded-shear
COMMON=(--out "$W" --jobs "$JOBS" --threads "$THREADS")
mkdir -p "$OUT"
step() { echo; echo "== $(date +%H:%M:%S) $*"; }

step "1/7 the seed's Table 4 refit (its Box-Behnken design, 29 runs; the target 36.23 deg)"
"$D" calibrate fit calibration/data/seed_table4.csv --model seed-cubic --snap-levels --response repose_angle_deg \
  --factor pairs.soil-soil.restitution=0.15:0.75 --factor pairs.soil-steel.restitution=0.2:0.5 \
  --factor pairs.soil-steel.friction=0.5:1.2 --factor pairs.soil-steel.rolling_friction=0.05:0.2 \
  --target 36.23 --out "$OUT/table4" | tee "$OUT/table4.log"
# The same data with a plain quadratic (15 terms): the seed's 25-term model leaves 4 degrees of
# freedom, all pure error, and passes through every one of its 24 edge runs.
"$D" calibrate fit calibration/data/seed_table4.csv --model quadratic --response repose_angle_deg \
  --factor pairs.soil-soil.restitution=0.15:0.75 --factor pairs.soil-steel.restitution=0.2:0.5 \
  --factor pairs.soil-steel.friction=0.5:1.2 --factor pairs.soil-steel.rolling_friction=0.05:0.2 \
  --target 36.23 --out "$OUT/table4_quadratic" > "$OUT/table4_quadratic.log"

step "2/7 the hand-picked bonded soil on the lab tests (repose, the shear peaks, at 3 mm)"
# With 5 replicate packings of each test (the model's own scatter, kept for every later version:
# each is judged with the same uncertainty, and the model is the mean of 3 packings).
"$D" compare "$M" --only "$LAB" --model "$HAND" --ledger "$L" "${COMMON[@]}"

step "3/7 the soil recalibrated to the seed's direct shear test (its peaks)"
"$D" recalibrate "$M" --only "$SHEAR" --model "$HAND" "${FITS[@]}" --name "$CAL" --no-scatter --ledger "$L" "${COMMON[@]}"
MODEL=$W/recalibrate-$CAL/model.toml

step "4/7 the calibrated soil on both lab tests"
"$D" compare "$M" --only "$LAB" --model "$MODEL" --ledger "$L" "${COMMON[@]}"

step "5/7 the loop asked what the lab tests together lack (${DIAGNOSE[*]:-every candidate})"
# The shear peaks ask for less friction than the repose angle does: the loop is asked about both.
"$D" diagnose "$M" --only "$LAB" --model "$MODEL" "${DIAGNOSE[@]}" "${COMMON[@]}" | tee "$OUT/diagnose.log"
# The answer used: the model with what the diagnosis supports (when it proposes one) goes on.
NEXT=$W/diagnose-$CAL-${LAB//,/+}/next_model.toml
FINAL=$MODEL
if [ -f "$NEXT" ]; then
  FINAL=$NEXT
  "$D" compare "$M" --only "$LAB" --model "$FINAL" --ledger "$L" "${COMMON[@]}"
fi

step "6/7 planting: the final and the hand-picked soil against the seed's planting results"
# One run at a time, with every thread the jobs would have had (--quick: the final soil only).
PLANT=(--out "$W" --jobs 1 --threads $((JOBS * THREADS)))
# Their own ledger: a ledger compares versions on the same data. The final soil first: the first
# model to plant settles the beds (OUT/loop/beds), and step 7's probes continue from them
# (--from-beds refuses another model's beds); the hand-picked soil then runs from t = 0.
"$D" compare "$M" --only planting-seed --model "$FINAL" --no-scatter --ledger "$L"_planting "${PLANT[@]}"
[ "$QUICK" = 1 ] || "$D" compare "$M" --only planting-seed --model "$HAND" --no-scatter --ledger "$L"_planting "${PLANT[@]}"

step "7/7 the loop asked where planting differs from the seed (full run only: ${PLANT_DIAGNOSE[*]:-skipped})"
if [ "$QUICK" = 0 ]; then
  # --ledger: the proposed model's checked errors join the planting ledger (the error after).
  "$D" diagnose "$M" --only planting-seed --model "$FINAL" "${PLANT_DIAGNOSE[@]}" --from-beds --ledger "$L"_planting "${PLANT[@]}" \
    | tee "$OUT/diagnose_planting.log"
  # The error before on the check's footing: the final soil as the mean of 3 packings with their
  # scatter (step 6 ran one packing; these runs exist now: the bed run and the first two replicates).
  "$D" compare "$M" --only planting-seed --model "$FINAL" --ledger "$L"_planting "${PLANT[@]}"
fi

step "report"
"$D" history "$L" > "$OUT/history.txt"
"$D" history "$L"_planting > "$OUT/history_planting.txt"
/usr/bin/python3 examples/seed/report.py "$OUT" "$M" "$FINAL" $([ "$QUICK" = 1 ] && echo --quick)
echo "wrote $OUT/REPORT.md"
