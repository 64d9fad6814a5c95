#!/usr/bin/env bash
# One quiet sitting: the cpu suite paused, every benchmark with the
# reference BLAS (LD_PRELOAD of netlib's libblas.so.3: the same binaries,
# as before the change) and with the linked OpenBLAS, alternating.
set -uo pipefail
cd /work/main
OUT=/work/bench_s4
NETLIB=/usr/lib/x86_64-linux-gnu/blas/libblas.so.3
pids=$(pgrep -f "bin-e1f3789/train/run")
for p in $pids; do kill -STOP $p; done
echo "=== $(date -u +%FT%TZ) paused (SIGSTOP) for the benchmark sitting" >> /work/cpu_suite/sittings.log
trap 'for p in $pids; do kill -CONT $p; done; echo "=== $(date -u +%FT%TZ) resumed (SIGCONT)" >> /work/cpu_suite/sittings.log' EXIT
sleep 5
echo "loadavg before: $(cat /proc/loadavg)" > $OUT/sitting.txt
lscpu | grep -E "Model name|^CPU\(s\)" >> $OUT/sitting.txt
B=bazel-bin/benchmarks
for round in 1 2; do
  for blas in netlib openblas; do
    pre=(); [ $blas = netlib ] && pre=(env LD_PRELOAD=$NETLIB)
    "${pre[@]}" $B/dqn --steps=3000 --learning_starts=500 2>/dev/null | tail -1 >> $OUT/dqn_$blas.jsonl
    "${pre[@]}" $B/dqn_driving --steps=600 2>/dev/null | tail -1 >> $OUT/dqn_driving_$blas.jsonl
  done
done
for blas in openblas netlib; do
  pre=(); [ $blas = netlib ] && pre=(env LD_PRELOAD=$NETLIB)
  "${pre[@]}" $B/train_step_vs_reference --batch=32 --size=64 --threads=1 --rounds=3 2>/dev/null | tail -1 >> $OUT/vs_reference_64_$blas.jsonl
  "${pre[@]}" $B/train_step_vs_reference --batch=8 --size=256 --threads=2 --rounds=3 2>/dev/null | tail -1 >> $OUT/vs_reference_256_$blas.jsonl
done
# Batch-1 inference (encoder + one GRU step), the RL agent's per-step cost.
for blas in netlib openblas; do
  pre=(); [ $blas = netlib ] && pre=(env LD_PRELOAD=$NETLIB)
  "${pre[@]}" env OMP_NUM_THREADS=1 $B/train_step --batch=32 --size=64 --threads=1 --steps=4 2>/dev/null | tail -1 >> $OUT/train_step_64_$blas.jsonl
done
# Memory: DQN with its replay full (6,000 steps > capacity 5,000), the
# loader's resident set at two dataset sizes (it must not grow with them).
bazel-bin/benchmarks/dqn --steps=6000 --learning_starts=500 2>/dev/null | tail -1 >> $OUT/dqn_full_replay.jsonl
for n in 8192 32768; do
  bazel-bin/benchmarks/loader --synthetic_steps=$n --batches=200 2>/dev/null | tail -1 >> $OUT/loader.jsonl
done
echo "loadavg after: $(cat /proc/loadavg)" >> $OUT/sitting.txt
