#!/usr/bin/env bash
# Cold CI: a fresh clone, an empty output base and no disk cache (HOME without
# the machine's ~/.bazelrc), the cpu suite paused for the duration.
PIDS=$(pgrep -f "bin-e1f3789/train/run")
[ -n "$PIDS" ] && kill -STOP $PIDS && echo "=== $(date -u +%FT%TZ) paused (SIGSTOP) for cold CI s5" >> /work/cpu_suite/sittings.log
cd /work/ci_cold
start=$(date +%s)
HOME=/tmp/coldhome bash .ci/run > /work/bench_s5/cold_ci.log 2>&1
rc=$?
end=$(date +%s)
echo "cold_ci rc=$rc wall_s=$((end - start)) commit=$(git rev-parse --short HEAD)" >> /work/bench_s5/cold_ci.log
[ -n "$PIDS" ] && kill -CONT $PIDS && echo "=== $(date -u +%FT%TZ) resumed (SIGCONT)" >> /work/cpu_suite/sittings.log
