#!/usr/bin/env bash
# Configures and builds dibble (Release) into build/.
set -euo pipefail
cd "$(dirname "$0")/.."
cmake --preset release > build-configure.log 2>&1 || { cat build-configure.log; exit 1; }
rm -f build-configure.log
cmake --build --preset release
