#!/usr/bin/env bash
# The training step beside the PyTorch reference, in one sitting on one
# machine: //benchmarks:train_step and benchmarks/reference/train_step.py
# (the same step; train_step_reference_check_test checks its loss against
# ours) with the same batch, size, threads and BLAS library, alternating
# (ours, reference, reference capped, ours, ...) so that load drifts hit all.
# The reference runs in oneDNN's default dispatch and capped to AVX2 (AVX
# where the CPU has no AVX2): on AVX-512 CPUs Debian's oneDNN 2.6 runs its
# thin convolutions 3-4x slower in the default (AVX-512 + bf16) dispatch, so
# the ratio is taken against the fastest configuration. Prints one JSON line:
# every figure (the median over --rounds), the ratio, the CPU and the load.
#
#   bazel run -c opt //benchmarks:train_step_vs_reference -- --batch=8 --size=256 --threads=2 [--rounds=3]
#
# The reference needs Debian's PyTorch (`apt-get install python3-torch`) in
# /usr/bin/python3 (a pyenv python3 earlier on PATH has no torch); without
# it the line says so and carries ours alone.
set -euo pipefail
batch=8 size=256 threads=2 steps=4 rounds=3 extra=()
for a in "$@"; do
  case "$a" in
    --batch=*) batch=${a#*=} ;; --size=*) size=${a#*=} ;; --threads=*) threads=${a#*=} ;;
    --steps=*) steps=${a#*=} ;; --rounds=*) rounds=${a#*=} ;;
    *) extra+=("$a") ;;
  esac
done
for v in "$batch" "$size" "$threads" "$steps" "$rounds"; do
  [[ "$v" =~ ^[1-9][0-9]*$ ]] || { echo "train_step_vs_reference: flags must be positive integers (got \"$v\")" >&2; exit 2; }
done
runfiles="${RUNFILES_DIR:-$0.runfiles}"
ours_bin="$runfiles/carnet_bench/benchmarks/train_step"
ref_py="$runfiles/carnet_bench/benchmarks/reference/train_step.py"
py=/usr/bin/python3
has_ref=1
"$py" -c "import torch" 2>/dev/null || has_ref=0
# The reference runs on the BLAS ours links (Debian's PyTorch takes whatever
# libblas.so.3 points at, which may be the slow reference BLAS): the folder
# of our BLAS, named by our first round, goes first on its library path.
# Both libraries are recorded.
ref_env=() ref_blas=""
# The reference's dispatches: the default, and the cap a PyTorch user on
# this CPU would try (ONEDNN_MAX_CPU_ISA).
cap=AVX2
grep -qw avx2 /proc/cpuinfo || cap=AVX
ours=() refs=() refs_capped=()
for ((r = 0; r < rounds; ++r)); do
  line=$(OMP_NUM_THREADS=$threads "$ours_bin" --batch="$batch" --size="$size" --threads="$threads" \
           --steps="$steps" --inference_frames=0 "${extra[@]}" | tail -1)
  ours+=("$line")
  [ "$has_ref" -eq 1 ] || continue
  if [ "$r" -eq 0 ]; then
    ours_blas=$("$py" -c "import json, sys; print(json.loads(sys.argv[1]).get('blas', ''))" "$line")
    case "$ours_blas" in /*) ref_env=(LD_LIBRARY_PATH="$(dirname "$ours_blas")${LD_LIBRARY_PATH:+:$LD_LIBRARY_PATH}") ;; esac
    ref_blas=$(env "${ref_env[@]}" "$py" -c "import os, torch; torch.mm(torch.ones(2, 2), torch.ones(2, 2))
print(next((os.path.realpath(l.split()[-1]) for l in open('/proc/self/maps') if 'blas' in l.split()[-1]), 'builtin'))")
  fi
  refs+=("$(env "${ref_env[@]}" OMP_NUM_THREADS=$threads "$py" "$ref_py" --batch="$batch" --size="$size" \
              --threads="$threads" --steps="$steps" | tail -1)")
  refs_capped+=("$(env "${ref_env[@]}" ONEDNN_MAX_CPU_ISA=$cap OMP_NUM_THREADS=$threads "$py" "$ref_py" \
                     --batch="$batch" --size="$size" --threads="$threads" --steps="$steps" | tail -1)")
done
printf '%s\n' "${ours[@]}" > "${TMPDIR:-/tmp}/tsvr_ours.$$"
printf '%s\n' "${refs[@]:-}" > "${TMPDIR:-/tmp}/tsvr_ref.$$"
printf '%s\n' "${refs_capped[@]:-}" > "${TMPDIR:-/tmp}/tsvr_refcap.$$"
"$py" - "${TMPDIR:-/tmp}/tsvr_ours.$$" "${TMPDIR:-/tmp}/tsvr_ref.$$" "$has_ref" "$ref_blas" \
  "${TMPDIR:-/tmp}/tsvr_refcap.$$" "$cap" <<'PY'
import json, os, statistics, sys
ours = [json.loads(l) for l in open(sys.argv[1]) if l.strip()]
refs = [json.loads(l) for l in open(sys.argv[2]) if l.strip()]
cpu = next((l.split(":", 1)[1].strip() for l in open("/proc/cpuinfo") if l.startswith("model name")), "?")
flags = open("/proc/cpuinfo").read()
isa = "avx512" if " avx512f" in flags else "avx2" if " avx2" in flags else "other"
out = {"bench": "train_step_vs_reference", "cpu": cpu, "cpu_isa": isa, "loadavg": os.getloadavg()[0],
       "batch_windows": ours[0].get("batch_windows", ours[0].get("batch")), "size": ours[0].get("size"),
       "threads": ours[0].get("threads"), "rounds": len(ours),
       "ours_frames_per_s": round(statistics.median(o["frames_per_s"] for o in ours), 2),
       "ours_runs": [round(o["frames_per_s"], 2) for o in ours], "ours_blas": ours[0].get("blas", "?"),
       "flop_per_frame": ours[0].get("flop_per_frame"),
       "ours_gflops": round(statistics.median(o.get("gflops", 0) for o in ours), 2)}
capped = [json.loads(l) for l in open(sys.argv[5]) if l.strip()]
if sys.argv[3] == "1" and refs:
    dispatches = {"default": refs, "ONEDNN_MAX_CPU_ISA=" + sys.argv[6]: capped}
    out["reference_torch"] = refs[0]["torch"]
    out["reference_blas"] = sys.argv[4]
    out["reference"] = {}
    for name, runs in dispatches.items():
        out["reference"][name] = {"frames_per_s": round(statistics.median(r["frames_per_s"] for r in runs), 2),
                                  "runs": [round(r["frames_per_s"], 2) for r in runs]}
    fastest = max(out["reference"], key=lambda n: out["reference"][n]["frames_per_s"])
    out["reference_fastest"] = fastest
    out["reference_frames_per_s"] = out["reference"][fastest]["frames_per_s"]
    # The ratio against the reference at its fastest dispatch, never a slower one.
    out["speedup"] = round(out["ours_frames_per_s"] / out["reference_frames_per_s"], 2)
else:
    out["reference"] = "not run: /usr/bin/python3 has no torch (apt-get install python3-torch)"
print(json.dumps(out))
PY
rm -f "${TMPDIR:-/tmp}/tsvr_ours.$$" "${TMPDIR:-/tmp}/tsvr_ref.$$" "${TMPDIR:-/tmp}/tsvr_refcap.$$"
