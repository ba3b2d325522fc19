#!/usr/bin/env bash
# The model-vs-measurement loop on a lab test declared in TOML (README.md here walks through it):
# twin data from a "real soil" with hidden cohesion, then compare, diagnose, recalibrate, history.
# Run from the repository root after building:  bash examples/custom_experiment/run.sh [WORK]   (about a minute, 2 cores)
set -euo pipefail
D=${DIBBLE:-./build/app/dibble}
E=examples/custom_experiment
W=${1:-custom}
mkdir -p "$W"
$D measurements $E/template.toml
# 0. The lab's data: here made by a model with a hidden effect (SJKR cohesion) plus noise.
$D synthesize $E/template.toml --model $E/truth_cohesion.toml --write "$W/measured.toml" --out "$W/truth"
$D measurements "$W/measured.toml"
# 1. The baseline model against it, recorded in a ledger.
$D compare "$W/measured.toml" --out "$W" --ledger "$W/ledger"
# 2. Which effect is missing? (the library's effects only; leave out --candidates to try the
#    model's own parameters too: twice the runs)
$D diagnose "$W/measured.toml" --out "$W" --candidates effects
# 3. Add cohesion and fit its strength (a 3-level design, a quadratic surface per sample).
$D recalibrate "$W/measured.toml" --model $E/with_cohesion.toml --fit pairs.soil-soil.cohesion_energy_density=1e4:4e4 \
   --out "$W" --ledger "$W/ledger"
# 4. The error, version by version.
$D history "$W/ledger"
