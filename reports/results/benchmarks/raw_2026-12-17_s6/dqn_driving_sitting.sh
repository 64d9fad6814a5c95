#!/usr/bin/env bash
# dqn_driving, suite paused: HEAD and e29bd2d (session 5's "old"), alternated. Run from a checkout root.
set -u
OUT=${1:-/work/bench_s6/dqn_sitting.jsonl}
PIDS=$(pgrep -f "bin-e1f3789/train/run")
[ -n "$PIDS" ] && kill -STOP $PIDS && echo "=== $(date -u +%FT%TZ) paused (SIGSTOP) for the dqn_driving sitting s6" >> /work/cpu_suite/sittings.log
sleep 20
echo "# $(date -u +%FT%TZ) $(lscpu | grep 'Model name' | sed 's/ \+/ /g') nproc=$(nproc) load=$(cut -d' ' -f1 /proc/loadavg)" >> "$OUT"
for round in 1 2 3; do
  for v in old head; do
    echo "{\"round\":$round,\"version\":\"$v\",\"line\":$(/work/bench_s6/${v}_dqn_driving --steps=2000 --learning_starts=100 2>/dev/null)}" >> "$OUT"
  done
done
[ -n "$PIDS" ] && kill -CONT $PIDS && echo "=== $(date -u +%FT%TZ) resumed (SIGCONT)" >> /work/cpu_suite/sittings.log
