#!/usr/bin/env bash
# One benchmark sitting: versions compared on one machine in one stretch of
# time, alternated round by round (machine speed drifts within a sitting),
# with whatever else runs here paused for the duration.
#
#   bash benchmarks/sitting.sh --out=FILE [--pause=PATTERN] [--log=FILE]
#       [--rounds=3] [--settle=20] LABEL=COMMAND [LABEL=COMMAND ...]
#
# Each round runs every COMMAND (through bash -c) in the order given and
# appends {"round": R, "version": "LABEL", "line": <its last stdout line>}
# to --out; a benchmark's last line is its JSON record. --out starts with a
# "# <time> <CPU> nproc=N load=L" line per sitting. --pause: processes whose
# command line matches PATTERN (pgrep -f) get SIGSTOP before the sitting and
# SIGCONT after it, also when a command fails or the sitting is interrupted;
# --log records both with their times (e.g. a long experiment's log of
# sittings, so that its wall time can leave the pauses out). --settle: seconds
# to wait after pausing, for the load to fall.
set -euo pipefail
out="" pattern="" log="/dev/null" rounds=3 settle=20
commands=()
for arg in "$@"; do
  case "$arg" in
    --out=*) out="${arg#--out=}" ;;
    --pause=*) pattern="${arg#--pause=}" ;;
    --log=*) log="${arg#--log=}" ;;
    --rounds=*) rounds="${arg#--rounds=}" ;;
    --settle=*) settle="${arg#--settle=}" ;;
    -*) echo "sitting.sh: unknown flag $arg" >&2; exit 2 ;;
    *=*) commands+=("$arg") ;;
    *) echo "sitting.sh: expected LABEL=COMMAND, got '$arg'" >&2; exit 2 ;;
  esac
done
[[ -n "$out" && ${#commands[@]} -gt 0 ]] || { echo "usage: sitting.sh --out=FILE [--pause=PATTERN] LABEL=COMMAND ..." >&2; exit 2; }
[[ "$rounds" =~ ^[1-9][0-9]*$ ]] || { echo "sitting.sh: --rounds=$rounds is not a positive integer" >&2; exit 2; }

paused=()
resume() {
  if [[ ${#paused[@]} -gt 0 ]]; then
    kill -CONT "${paused[@]}" 2> /dev/null || true
    echo "$(date -u +%FT%TZ) resumed (SIGCONT)" >> "$log"
    paused=()
  fi
}
trap resume EXIT
trap 'exit 130' INT TERM
if [[ -n "$pattern" ]]; then
  # Never this script or its subshells (their command lines hold the pattern
  # too); a pid that is gone by now was one of those.
  for pid in $(pgrep -f "$pattern" || true); do
    ppid=$(ps -o ppid= -p "$pid" 2> /dev/null | tr -d ' ') || continue
    [[ -n "$ppid" && "$pid" != "$$" && "$ppid" != "$$" ]] && paused+=("$pid")
  done
  if [[ ${#paused[@]} -gt 0 ]]; then
    kill -STOP "${paused[@]}"
    echo "$(date -u +%FT%TZ) paused (SIGSTOP) ${#paused[@]} processes for a benchmark sitting ($out)" >> "$log"
    sleep "$settle"
  fi
fi

cpu=$(lscpu | sed -n 's/^Model name: *//p' | head -1)
echo "# $(date -u +%FT%TZ) $cpu nproc=$(nproc) load=$(cut -d' ' -f1 /proc/loadavg)" >> "$out"
for ((round = 1; round <= rounds; round++)); do
  for entry in "${commands[@]}"; do
    label="${entry%%=*}" command="${entry#*=}"
    line=$(bash -c "$command" 2> /dev/null | tail -1)
    [[ "$line" == \{* ]] || { echo "sitting.sh: $label printed no JSON line last: '$line'" >&2; exit 1; }
    echo "{\"round\":$round,\"version\":\"$label\",\"line\":$line}" >> "$out"
  done
done
