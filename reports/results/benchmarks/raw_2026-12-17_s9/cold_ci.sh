#!/usr/bin/env bash
# Cold CI in one sitting: `bash .ci/run` in a fresh clone, an empty output
# base and no disk cache (HOME without the machine's ~/.bazelrc), the cpu
# suite paused (SIGSTOP) for the duration. Usage: cold_ci.sh <clone dir> <label>
DIR=$1; LABEL=$2
PIDS=$(pgrep -f "suite4_src/bazel-bin/experiments/suite.runfiles")
[ -n "$PIDS" ] && kill -STOP $PIDS && echo "$(date -u +%FT%TZ) paused (SIGSTOP) for cold CI $LABEL" >> /work/cpu_suite4/sittings.log
rm -rf /tmp/coldhome_$LABEL && mkdir -p /tmp/coldhome_$LABEL
cd "$DIR"
start=$(date +%s)
HOME=/tmp/coldhome_$LABEL bash .ci/run > /work/bench_s9/cold_ci_$LABEL.log 2>&1
rc=$?
end=$(date +%s)
echo "cold_ci $LABEL rc=$rc wall_s=$((end - start)) commit=$(git rev-parse --short HEAD) start=$(date -u -d @$start +%FT%TZ)" | tee -a /work/bench_s9/cold_ci_$LABEL.log >> /work/bench_s9/summary.txt
HOME=/tmp/coldhome_$LABEL bazel shutdown 2>/dev/null
[ -n "$PIDS" ] && kill -CONT $PIDS && echo "$(date -u +%FT%TZ) resumed (SIGCONT)" >> /work/cpu_suite4/sittings.log
