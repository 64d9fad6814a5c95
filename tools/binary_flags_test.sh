#!/usr/bin/env bash
# Every binary refuses a flag out of range (negative counts, zero sizes,
# empty required paths, unknown names) with exit status 2 and a message
# naming the flag and the value, before it writes anything.
set -uo pipefail
source core/expect_refusal.sh
t="$TEST_TMPDIR"
expect_refusal "--steps=0: must be at least 1" envs/record --out="$t/r" --steps=0
expect_refusal "--size=0: must be in [16, 4096]" envs/record --out="$t/r" --size=0
expect_refusal "--out is required" envs/record
expect_refusal "--max_episode_steps=-5: must be at least 1" envs/record --out="$t/r" --max_episode_steps=-5
expect_refusal "--steps=-1: must be at least 0" envs/snapshot --out="$t/s" --steps=-1
expect_refusal "--size=8: must be in [16, 4096]" envs/snapshot --out="$t/s" --size=8
expect_refusal "--spec is required" train/run --out="$t/runs"
expect_refusal "--out is required" train/run --spec=x.json --out=
expect_refusal "--logs=0: must be at least 1" data/make_synthetic --out="$t/m" --logs=0
expect_refusal "--steps_per_log=-3: must be at least 1" data/make_synthetic --out="$t/m" --steps_per_log=-3
expect_refusal "--out is required" data/make_synthetic
expect_refusal "--num_frames=0: must be at least 1" data/verify "$t/m" --num_frames=0
expect_refusal "--delta=-1: must be at least 1" data/verify "$t/m" --delta=-1
expect_refusal "--size=0: must be in [1, 4096]" data/import_udacity --csv_dir="$t/c" --out="$t/u" --size=0
expect_refusal "--out is required" data/import_udacity --csv_dir="$t/c"
expect_refusal "--steps=0: must be at least 1" baselines/world_models/dream --frames=a.png --steps=0
expect_refusal "--temperature=-1: must be a finite number in [0, 100]" baselines/world_models/dream --frames=a.png --temperature=-1
expect_refusal "--carnet_rnn=\"rnn\": must be one of gru, lstm" baselines/world_models/dream --frames=a.png --carnet_rnn=rnn
expect_refusal "--frames is required" baselines/world_models/dream
expect_refusal "--out is required" rl/train_dqn --run_dir="$t/x"
expect_refusal "--stop_after_step=-1: must be at least 0" rl/train_dqn --out="$t/d" --stop_after_step=-1
expect_refusal "--threads=0: must be at least 1" tools/check_parity --threads=0
expect_refusal "--size=0: must be in [16, 4096]" tools/stack_check/stack_check --size=0
expect_refusal "--seeds=-1: must be at least 0" experiments/runner --experiment=imitation_sim --seeds=-1 --out="$t/e"
expect_refusal "--jobs=0: must be at least 1" experiments/runner --experiment=imitation_sim --jobs=0 --out="$t/e"
expect_refusal "--profile=\"gpu\": must be one of smoke, cpu, paper" experiments/runner --experiment=imitation_sim --profile=gpu --out="$t/e"
expect_refusal "--launcher=\"k8s\": must be one of local, slurm" experiments/runner --experiment=imitation_sim --launcher=k8s --out="$t/e"
# Nothing was written by a refused command.
if [ -n "$(ls -A "$t" 2>/dev/null)" ]; then echo "FAIL: refused commands wrote: $(ls -A "$t")"; failures=$((failures + 1)); fi
echo "$failures failure(s)"
[ "$failures" -eq 0 ]
