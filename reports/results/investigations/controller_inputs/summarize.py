#!/usr/bin/env python3
"""probes.csv (run_probes.py) as the README's tables: test accuracy per
experiment, model and controller input (mean +- sd over seeds, and each
seed), then the paired differences the reading rests on, with 95% t
intervals over seeds (a pair is one seed: same backbone, same split).

  summarize.py probes.csv > tables.md
"""
import csv
import statistics
import sys

# Two-sided 95% quantiles of Student's t, by degrees of freedom.
T975 = {1: 12.706, 2: 4.303, 3: 3.182, 4: 2.776, 5: 2.571, 6: 2.447, 7: 2.365, 8: 2.306, 9: 2.262}

LABEL = {("wm", "z_h"): "World Models, [z, h] (the paper's input)",
         ("wm", "z"): "World Models, z alone",
         ("wm", "h"): "World Models, h alone",
         ("wm_ms_ssim", "z_h"): "World Models, MS-SSIM reconstruction (not in the paper), [z, h]",
         ("wm_ms_ssim", "z"): "World Models, MS-SSIM reconstruction, z alone",
         ("wm_ms_ssim", "h"): "World Models, MS-SSIM reconstruction, h alone",
         ("carnet128", "predictions"): "CARNet-128, [l(3\\|2), l(4\\|3)] (the paper's input)",
         ("carnet128", "codes"): "CARNet-128, its encoder's [z(2), z(3)]",
         ("carnet128", "code_and_prediction"): "CARNet-128, [z(3), l(4\\|3)]"}

# (minuend, subtrahend, what the difference measures)
DIFFERENCES = [
    (("wm", "z_h"), ("carnet128", "predictions"), "claim's comparison: World Models - CARNet-128, as published"),
    (("wm", "z"), ("wm", "z_h"), "World Models: z alone - [z, h] (what h adds, negated)"),
    (("wm", "h"), ("wm", "z_h"), "World Models: h alone - [z, h] (what z adds, negated)"),
    (("carnet128", "codes"), ("carnet128", "predictions"), "CARNet-128: encoder codes - GRU predictions"),
    (("carnet128", "code_and_prediction"), ("carnet128", "predictions"), "CARNet-128: [z(3), l(4\\|3)] - GRU predictions"),
    (("wm", "z_h"), ("carnet128", "code_and_prediction"), "same form, [code, recurrent state]: World Models - CARNet-128"),
    (("wm", "z"), ("carnet128", "codes"), "codes alone: World Models' z(3) - CARNet's [z(2), z(3)]"),
    (("wm_ms_ssim", "z"), ("carnet128", "codes"),
     "codes alone, same image loss: MS-SSIM World Models' z(3) - CARNet's [z(2), z(3)]"),
]


def interval(values):
    n = len(values)
    mean = statistics.mean(values)
    if n < 2:
        return mean, float("nan"), float("nan")
    half = T975[n - 1] * statistics.stdev(values) / n ** 0.5
    return mean, mean - half, mean + half


def main():
    rows = list(csv.DictReader(open(sys.argv[1])))
    acc = {}
    for r in rows:
        acc[(r["experiment"], r["model"], r["features"], int(r["seed"]))] = float(r["test_accuracy"])
        if r["features"] in ("z_h", "predictions"):
            assert float(r["test_accuracy"]) == float(r["suite_test_accuracy"]), f"control differs from the suite: {r}"
    experiments = list(dict.fromkeys(r["experiment"] for r in rows))  # in the order run_probes ran them
    commits = sorted({r["commit"] for r in rows})
    print(f"From {len(rows)} probes of train/run at {', '.join(c[:7] for c in commits)} "
          f"(clean: {all(r['clean'] == 'True' for r in rows)}); every control equals the suite's run bitwise.\n")
    for e in experiments:
        seeds = sorted({k[3] for k in acc if k[0] == e})
        print(f"### {e}: test accuracy (%), {len(seeds)} seeds\n")
        print("| controller input | mean ± sd | " + " | ".join(f"s{s}" for s in seeds) + " |")
        print("|:--|--:|" + "--:|" * len(seeds))
        for (m, f), label in LABEL.items():
            v = [acc[(e, m, f, s)] for s in seeds if (e, m, f, s) in acc]
            if not v:
                continue
            sd = statistics.stdev(v) if len(v) > 1 else float("nan")
            print(f"| {label} | {statistics.mean(v):.2f} ± {sd:.2f} | " + " | ".join(f"{x:.2f}" for x in v) + " |")
        print(f"\n### {e}: paired differences (points), 95% t interval over seeds\n")
        print("| difference | mean | 95% CI | " + " | ".join(f"s{s}" for s in seeds) + " |")
        print("|:--|--:|:--|" + "--:|" * len(seeds))
        for a, b, label in DIFFERENCES:
            if any((e, *x, s) not in acc for x in (a, b) for s in seeds):
                continue  # a model this experiment does not have
            d = [acc[(e, *a, s)] - acc[(e, *b, s)] for s in seeds]
            mean, lo, hi = interval(d)
            print(f"| {label} | {mean:+.2f} | [{lo:+.2f}, {hi:+.2f}] | " + " | ".join(f"{x:+.2f}" for x in d) + " |")
        print()


if __name__ == "__main__":
    main()
