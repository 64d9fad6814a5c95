#!/usr/bin/env python3
"""The controller-input probes of claims 1 and 2, on a finished suite tree.

For each imitation experiment, seed and model (World Models, CARNet-128,
and where the experiment has it World Models with MS-SSIM reconstruction) of
SUITE_OUT, the suite's own run spec again with only its controller stage's
options.features changed: World Models' head on [z, h] (the paper's input,
a control that must give the suite's number), on z alone and on h alone;
CARNet's head on its predictions (the paper's, the control), on its
encoder's codes of the same two frames, and on the latest code with the
latest prediction. The backbone stages are the suite's,
read from its stage store (the run fails this script if it trained one), so
the heads differ from the suite's only in what they read.

  run_probes.py --suite_out=DIR --stage_store=DIR --run=TRAIN_RUN --out=DIR [--jobs=2]
                [--experiments=imitation_sim,imitation_real] [--seeds=0,1,2]

Writes OUT/<experiment>-<model>-<features>-s<seed>/ (train/run's run
directories) and OUT/probes.csv, one line per probe.
"""
import argparse
import concurrent.futures
import csv
import glob
import json
import os
import subprocess
import sys

FEATURES = {"wm": ["z_h", "z", "h"], "carnet128": ["predictions", "codes", "code_and_prediction"],
            # World Models with CARNet's image loss (imitation_sim only): a VAE's code against an
            # autoencoder's under the same reconstruction loss.
            "wm_ms_ssim": ["z_h", "z", "h"]}


def suite_spec(suite_out, experiment, model, seed):
    paths = glob.glob(os.path.join(suite_out, experiment, "runs", model, f"s{seed}-*", "run_spec.json"))
    if len(paths) != 1:
        sys.exit(f"run_probes: {experiment}/{model}/s{seed}: expected one run_spec.json, found {paths}")
    with open(paths[0]) as f:
        return json.load(f), os.path.dirname(paths[0])


def suite_result(run_parent):
    results = glob.glob(os.path.join(run_parent, "*", "result.json"))
    with open(results[0]) as f:
        return json.load(f)


def probe(args, experiment, model, seed, features):
    spec, run_parent = suite_spec(args.suite_out, experiment, model, seed)
    name = f"{experiment}-{model}-{features}-s{seed}"
    spec["name"] = name
    spec["stages"][-1].setdefault("options", {})["features"] = features
    out = os.path.join(args.out, name)
    os.makedirs(out, exist_ok=True)
    with open(os.path.join(out, "probe_spec.json.tmp"), "w") as f:
        json.dump(spec, f, indent=1, sort_keys=True)
    os.replace(os.path.join(out, "probe_spec.json.tmp"), os.path.join(out, "probe_spec.json"))
    with open(os.path.join(out, "train.log"), "w") as log:
        rc = subprocess.call([args.run, f"--spec={out}/probe_spec.json", f"--out={out}",
                              f"--stage_store={args.stage_store}"], stdout=log, stderr=subprocess.STDOUT)
    if rc != 0:
        sys.exit(f"run_probes: {name} failed (rc {rc}), see {out}/train.log")
    (run_dir,) = [d for d in glob.glob(os.path.join(out, name + "-*")) if os.path.isdir(d)]
    with open(os.path.join(run_dir, "run.json")) as f:
        run = json.load(f)
    trained = [s for s, e in run["shared_stages"].items() if e["trained"] and s != spec["stages"][-1]["name"]]
    if trained:
        sys.exit(f"run_probes: {name} trained {trained}: its backbone is not the suite's (another stage key)")
    with open(os.path.join(run_dir, "result.json")) as f:
        result = json.load(f)
    head = result["stages"][-1]
    suite = suite_result(run_parent)["stages"][-1]
    return {"experiment": experiment, "model": model, "features": features, "seed": seed,
            "test_accuracy": head["test"]["accuracy"], "val_accuracy": head["best"]["val_accuracy"],
            "test_majority_rate": head["test"]["majority_rate"], "best_epoch": head["best_epoch"],
            "epochs_run": head["epochs_run"], "stopped_early": head["stopped_early"],
            "suite_test_accuracy": suite["test"]["accuracy"], "commit": run["builds"][0]["git_commit"],
            "clean": run["builds"][0]["git_dirty"] == "false"}


def main():
    p = argparse.ArgumentParser()
    p.add_argument("--suite_out", required=True)
    p.add_argument("--stage_store", required=True)
    p.add_argument("--run", required=True)
    p.add_argument("--out", required=True)
    p.add_argument("--jobs", type=int, default=2)
    p.add_argument("--experiments", default="imitation_sim,imitation_real")
    p.add_argument("--seeds", default="0,1,2")
    args = p.parse_args()
    todo = [(e, m, int(s), f) for e in args.experiments.split(",") for m in FEATURES
            if glob.glob(os.path.join(args.suite_out, e, "runs", m)) for s in args.seeds.split(",") for f in FEATURES[m]]
    with concurrent.futures.ThreadPoolExecutor(args.jobs) as pool:
        rows = list(pool.map(lambda t: probe(args, *t), todo))
    path = os.path.join(args.out, "probes.csv")
    with open(path + ".tmp", "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(rows)
    os.replace(path + ".tmp", path)
    for r in rows:
        print(f'{r["experiment"]:15s} {r["model"]:10s} {r["features"]:12s} s{r["seed"]} '
              f'test {r["test_accuracy"]:.2f} (suite {r["suite_test_accuracy"]:.2f})')


if __name__ == "__main__":
    main()
