#!/usr/bin/env bash
# Installs what is missing, builds, and runs the main job on its built-in default: the coupled
# planting run (builtin:planting = examples/planting.toml, about 3 minutes on 2 cores), then plots it.
# Extra arguments go to `dibble run` (e.g. a scenario file, --set key=value).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
bash scripts/build.sh
./build/app/dibble run --out out --threads "$(nproc)" "$@"
if [ $# -eq 0 ]; then
  /usr/bin/python3 examples/plot_planting.py out/results.h5 out/planting.png
fi
