#!/usr/bin/env bash
# A/B timing of dibble binaries on one command, alternating run by run (this machine's speed comes
# and goes; see docs/benchmarks.md). Prints each binary's times and their median.
# Usage: bench/ab.sh N 'command using $BIN' binaryA binaryB [...]
#   The command is run by bash with BIN set to each binary in turn; the time taken is the first
#   "wall X s" or "X s wall" it prints (dibble bench / a run's summary), else the command's own
#   elapsed time. PAUSE=<pattern> in the environment stops every process whose command line
#   matches it (pgrep -f; this script and its parent excepted) for the duration and continues
#   them after: a background job, even at nice 19, slowed two-thread runs here by up to 20 %
#   (docs/benchmarks.md, "Two threads"). A campaign's runs have process groups of their own:
#   stopping the job's group alone misses them.
set -euo pipefail
[ $# -ge 3 ] || { sed -n 2,11p "$0"; exit 1; }
N=$1 CMD=$2
shift 2
[[ "$N" =~ ^[1-9][0-9]*$ ]] || { echo "ab.sh: N must be a positive whole number of rounds, got '$N'" >&2; exit 1; }
for b in "$@"; do [ -x "$b" ] && [ -f "$b" ] || { echo "ab.sh: $b is not an executable binary" >&2; exit 1; }; done
paused=()
if [ -n "${PAUSE:-}" ]; then
  for p in $(pgrep -f -- "$PAUSE" || true); do
    [ "$p" = "$$" ] || [ "$p" = "$PPID" ] || paused+=("$p")
  done
  [ ${#paused[@]} -gt 0 ] && kill -STOP "${paused[@]}" 2>/dev/null || true
  trap '[ ${#paused[@]} -gt 0 ] && kill -CONT "${paused[@]}" 2>/dev/null || true' EXIT
  echo "paused ${#paused[@]} process(es) matching '$PAUSE'"
fi
declare -A T
for _ in $(seq "$N"); do
  for b in "$@"; do
    start=$(date +%s.%N)
    if ! out=$(BIN="$b" bash -c "$CMD" 2>&1); then
      echo "ab.sh: the command failed with $b; its last lines:" >&2
      echo "$out" | tail -5 >&2
      exit 1
    fi
    t=$(echo "$out" | grep -oE "wall [0-9.]+ s|[0-9.]+ s wall" | grep -oE "[0-9.]+" | head -1 || true)
    [ -n "$t" ] || t=$(awk -v a="$start" -v b="$(date +%s.%N)" 'BEGIN {printf "%.3f", b - a}')
    T[$b]="${T[$b]:-} $t"
  done
done
for b in "$@"; do
  med=$(echo "${T[$b]}" | tr ' ' '\n' | grep . | sort -n | awk '{a[NR] = $1} END {print a[int((NR + 1) / 2)]}')
  echo "$b:${T[$b]}  median $med"
done
