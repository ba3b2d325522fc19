#!/usr/bin/env bash
# Installs what is missing, builds, and runs the main job on its built-in default.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
bash scripts/build.sh
./build/app/dibble run --out out "$@"
