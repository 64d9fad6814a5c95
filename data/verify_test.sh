#!/usr/bin/env bash
# //data:verify on a good dataset (exit 0, JSON with the splits) and on one
# with a corrupted byte (exit 1, message naming the shard and the checksum).
set -euo pipefail
dir="$TEST_TMPDIR/ds"
data/make_synthetic --out="$dir" --logs=7 --steps_per_log=30 --size=8 --cameras=front,rear >/dev/null
out=$(data/verify "$dir" --run_seed=3)
echo "$out"
grep -q '"ok":true' <<<"$out"
grep -q '"steps":210' <<<"$out"
grep -q '"test":{"logs":1,"steps":30,"window_action_classes":\[' <<<"$out"
printf '\xff\xff' | dd of="$dir/shard_000003.bin" bs=1 seek=200 conv=notrunc status=none
if data/verify "$dir" 2>err.txt; then echo "verify passed a corrupted dataset"; exit 1; fi
cat err.txt
grep -q 'shard_000003.bin (log "log_3", steps 0..29): corrupted: XXH3-64 is' err.txt
truncate -s -1 "$dir/shard_000001.bin"
if data/verify "$dir" 2>err.txt; then echo "verify passed a truncated dataset"; exit 1; fi
grep -q 'shard_000001.bin (log "log_1", steps 0..29): truncated' err.txt
