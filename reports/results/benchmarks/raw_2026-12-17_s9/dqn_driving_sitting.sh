#!/usr/bin/env bash
# dqn_driving, the cpu suite paused: old (25cdf52, LibTorch autograd head) and
# new (the flat Q head of rl/q_head.h), alternated, 3 rounds of 2,000 agent steps.
set -u
OUT=${1:-/work/bench_s9/dqn_sitting.jsonl}
PIDS=$(pgrep -f "suite4_src/bazel-bin/experiments/suite.runfiles")
[ -n "$PIDS" ] && kill -STOP $PIDS && echo "$(date -u +%FT%TZ) paused (SIGSTOP) for the dqn_driving sitting s9" >> /work/cpu_suite4/sittings.log
sleep 20
echo "# $(date -u +%FT%TZ) $(lscpu | grep 'Model name' | sed 's/ \+/ /g') nproc=$(nproc) load=$(cut -d' ' -f1 /proc/loadavg)" >> "$OUT"
for round in 1 2 3; do
  for v in old new; do
    echo "{\"round\":$round,\"version\":\"$v\",\"line\":$(/work/bench_s9/${v}_dqn_driving --steps=2000 --learning_starts=100 2>/dev/null)}" >> "$OUT"
  done
done
[ -n "$PIDS" ] && kill -CONT $PIDS && echo "$(date -u +%FT%TZ) resumed (SIGCONT)" >> /work/cpu_suite4/sittings.log
