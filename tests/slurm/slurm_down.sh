#!/usr/bin/env bash
# Stops the test cluster of tests/slurm/slurm_up.sh DIR by its pid files (munged stays: it is
# the machine's).
DIR=$1
if [ "$(id -u)" -ne 0 ] && sudo -n true 2> /dev/null; then exec sudo -n bash "$0" "$@"; fi
for d in slurmd slurmctld; do
  f=$DIR/$d.pid
  [ -s "$f" ] || continue
  pid=$(cat "$f")
  kill "$pid" 2> /dev/null || continue
  for _ in $(seq 50); do kill -0 "$pid" 2> /dev/null || break; sleep 0.1; done
  kill -9 "$pid" 2> /dev/null || true
done
