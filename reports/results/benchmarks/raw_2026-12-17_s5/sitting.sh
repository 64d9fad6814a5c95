#!/usr/bin/env bash
# One sitting, suite paused: old (e29bd2d) and new (HEAD) simulator and DQN
# step, alternated, 3 rounds. Run from a checkout root (envs/towns).
set -u
OUT=${1:-/work/bench_s5/raw.jsonl}
PIDS=$(pgrep -f "bin-e1f3789/train/run")
[ -n "$PIDS" ] && kill -STOP $PIDS && echo "=== $(date -u +%FT%TZ) paused (SIGSTOP) for bench sitting s5" >> /work/cpu_suite/sittings.log
sleep 20
echo "# $(date -u +%FT%TZ) $(lscpu | grep 'Model name' | sed 's/ \+/ /g') nproc=$(nproc) load=$(cut -d' ' -f1 /proc/loadavg)" >> "$OUT"
for round in 1 2 3; do
  for v in old new; do
    echo "{\"round\":$round,\"version\":\"$v\",\"line\":$(/work/bench_s5/${v}_env_step --size=64 --steps=2000 2>/dev/null)}" >> "$OUT"
    echo "{\"round\":$round,\"version\":\"$v\",\"line\":$(/work/bench_s5/${v}_dqn_driving --steps=2000 --learning_starts=100 2>/dev/null)}" >> "$OUT"
    echo "{\"round\":$round,\"version\":\"$v\",\"lp_num_threads\":0,\"line\":$(LP_NUM_THREADS=0 /work/bench_s5/${v}_dqn_driving --steps=2000 --learning_starts=100 2>/dev/null)}" >> "$OUT"
  done
done
[ -n "$PIDS" ] && kill -CONT $PIDS && echo "=== $(date -u +%FT%TZ) resumed (SIGCONT)" >> /work/cpu_suite/sittings.log
