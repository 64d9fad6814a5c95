#!/usr/bin/env bash
# The BatchNorm-statistics probe of issue 17: the suite's carnet128 s0
# autoencoder stage (same spec, seed, data) for 1, 3 and 25 epochs, from the
# binary of clean commit c00d1d8 (//train:run).
set -euo pipefail
cd "$(dirname "$0")"
for e in 1 3; do ./run_bin --spec=probe_spec_e$e.json --out=out > probe_e$e.log 2>&1; done
./run_bin --spec=probe_spec.json --out=out > probe.log 2>&1
