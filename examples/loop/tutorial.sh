#!/usr/bin/env bash
# The model-vs-measurement loop on shipped data (examples/loop/README.md walks through it):
# baseline, compare, diagnose, add the effect, recalibrate, compare, history.
# Run from the repository root after building:  bash examples/loop/tutorial.sh [WORK]   (~15 min, 2 cores)
set -euo pipefail
D=${DIBBLE:-./build/app/dibble}
M=examples/loop/field_measurements.toml
W=${1:-tutorial}
$D measurements $M
# 1. The baseline model (the scenarios as shipped) against the measurements, recorded in a ledger.
$D compare $M --out $W --ledger $W/ledger
# 2. Which effect is missing?
$D diagnose $M --out $W --name with-cohesion
# 3. The diagnosis wrote the model with the best supported effect at its fitted strength: compare it.
$D compare $M --model $W/diagnose-baseline/next_model.toml --out $W --ledger $W/ledger
# 4. Recalibrate the cohesion's strength (a 3-level design, a quadratic surface per sample, a
#    verification run), on the baseline with SJKR cohesion (the diagnosis may propose dmt between
#    soil particles instead: in these tests the two forms look alike).
$D recalibrate $M --model examples/loop/with_cohesion.toml --fit pairs.soil-soil.cohesion_energy_density=1e4:3.5e4 \
   --name cohesion-recalibrated --out $W --ledger $W/ledger
# 5. The error, version by version.
$D history $W/ledger
