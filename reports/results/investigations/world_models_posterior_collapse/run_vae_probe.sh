#!/usr/bin/env bash
# The suite's World Models seed-0 VAE stage for 20 epochs, with the reference
# KL weight (1) and with 1/128, from the //train:run binary of c00d1d8.
set -euo pipefail
cd "$(dirname "$0")"
for n in wm_kl128 wm_kl1; do ./run_bin --spec=vae_probe_$n.json --out=out_vae > vae_probe_$n.log 2>&1; done
