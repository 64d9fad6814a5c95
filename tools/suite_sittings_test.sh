#!/usr/bin/env bash
# tools/suite_sittings.sh on a stand-in suite binary: the plan's steps run in
# order, a done step is skipped when started again, a failed sitting stops the
# list, the pilot step snapshots the tree without checkpoints and renders its
# power table, and pause/cont stop and continue the running sitting.
set -euo pipefail
script="${TEST_SRCDIR:-$(cd "$(dirname "$0")/.." && pwd)/..}/carnet_bench/tools/suite_sittings.sh"
[[ -f "$script" ]] || script="$(cd "$(dirname "$0")" && pwd)/suite_sittings.sh"
dir="$(mktemp -d "${TEST_TMPDIR:-/tmp}/suite_sittings.XXXXXX")"
fail() { echo "FAIL: $*" >&2; cat "$dir/steps.log" >&2; exit 1; }

mkdir -p "$dir/bin" "$dir/out/exp/runs/v/s0/checkpoints"
echo weights > "$dir/out/exp/runs/v/s0/checkpoints/last.pt"
echo '{}' > "$dir/out/exp/runs/v/s0/result.json"
# The stand-in suite logs its arguments, waits while $dir/hold exists, and
# fails on the experiment "broken".
cat > "$dir/bin/suite" << EOF
#!/usr/bin/env bash
echo "suite \$*" >> "$dir/calls"
while [[ -f "$dir/hold" ]]; do sleep 0.1; done
[[ "\$*" != *broken* ]]
EOF
cat > "$dir/bin/render" << EOF
#!/usr/bin/env bash
echo "power of \$*"
EOF
chmod +x "$dir/bin/suite" "$dir/bin/render"

printf 'sitting 3 exp  # the pilot\n\npilot snap\nsitting 5 exp,other\n' > "$dir/plan"
bash "$script" "$dir" work
[[ "$(grep -c '^suite ' "$dir/calls")" == 2 ]] || fail "two sittings expected: $(cat "$dir/calls")"
grep -q -- "--seeds=3 --suite_experiments=exp --out=$dir/out --data_root=$dir/data" "$dir/calls" || fail "first sitting: $(cat "$dir/calls")"
grep -q -- "--seeds=5 --suite_experiments=exp,other " "$dir/calls" || fail "second sitting: $(cat "$dir/calls")"
[[ -f "$dir/snap/exp/runs/v/s0/result.json" ]] || fail "the snapshot lacks the run record"
[[ ! -e "$dir/snap/exp/runs/v/s0/checkpoints" ]] || fail "the snapshot holds checkpoints"
[[ "$(cat "$dir/snap.md")" == "power of --tree=$dir/snap --plan_power --published=$dir/bin/render.runfiles/carnet_bench/reports/published/published.json" ]] || fail "power table: $(cat "$dir/snap.md")"
order="$(sed -n 's/^[^ ]* \(begin\|done\) //p' "$dir/steps.log" | tr '\n' '|')"
[[ "$order" == "sitting 3 exp|sitting 3 exp|pilot snap|pilot snap|sitting 5 exp,other|sitting 5 exp,other|" ]] ||
  fail "steps out of order: $order"

# Started again: nothing to do. A new step that fails stops the list there.
printf 'sitting 3 exp\nsitting 5 broken\nsitting 5 exp\n' > "$dir/plan"
: > "$dir/calls"
bash "$script" "$dir" work
[[ "$(cat "$dir/calls")" == "suite --suite --profile=cpu --jobs=2 --seeds=5 --suite_experiments=broken --out=$dir/out --data_root=$dir/data" ]] ||
  fail "after a failure: $(cat "$dir/calls")"
grep -q " failed sitting 5 broken rc=1$" "$dir/steps.log" || fail "the failure is not logged"
status="$(bash "$script" "$dir" status)"
[[ "$status" == *"done     sitting 3 exp"*"to do    sitting 5 broken"*"to do    sitting 5 exp"*"not running"* ]] ||
  fail "status: $status"

# In the background: paused, the sitting's processes are stopped (state T).
printf 'sitting 7 exp\n' > "$dir/plan"
touch "$dir/hold"
rm "$dir/start.pid"  # the foreground `work` calls above left theirs
bash "$script" "$dir" start > /dev/null
for _ in $(seq 100); do [[ -f "$dir/start.pid" ]] && break; sleep 0.1; done
bash "$script" "$dir" pause "the test" || fail "pause"
sleep 0.5
pgid="$(cat "$dir/start.pid")"
states="$(ps -o stat= -g "$pgid" | cut -c1 | sort -u | tr -d '\n')"
[[ "$states" == T ]] || fail "paused group states: $states"
bash "$script" "$dir" cont
rm "$dir/hold"
for _ in $(seq 100); do grep -q " stop$" <(tail -1 "$dir/steps.log") && break; sleep 0.1; done
grep -q " paused: the test$" "$dir/steps.log" && grep -q " resumed$" "$dir/steps.log" && grep -q " done sitting 7 exp$" "$dir/steps.log" ||
  fail "background log: $(cat "$dir/steps.log")"
echo PASS
