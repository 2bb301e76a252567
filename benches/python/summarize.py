#!/usr/bin/env python3
"""Summarizes one run of benches/python/run.sh: reads DIR/<planner>-<seed>.json (the JSON
each planner printed) and prints a Markdown table and the ratios of the medians.

Usage: summarize.py DIR
"""
import json
import os
import statistics
import sys

import numpy as np

PLANNERS = [
    ("rust2", "contact-rrt, 2 threads"),
    ("rust1", "contact-rrt, 1 thread"),
    ("python", "Python baseline, 1 process"),
]


def load(d, key):
    out = []
    for f in sorted(os.listdir(d)):
        if f.startswith(key + "-") and f.endswith(".json"):
            with open(os.path.join(d, f)) as fh:
                text = fh.read().strip()
            if not text:
                sys.exit(f"summarize.py: {f} is empty (the planner printed nothing)")
            out.append(json.loads(text))
    return out


def main():
    d = sys.argv[1]
    with open(os.path.join(d, "meta.json")) as fh:
        meta = json.load(fh)
    rows, medians = [], {}
    for key, label in PLANNERS:
        runs = load(d, key)
        if not runs:
            continue
        ms = np.array([r["timings"]["total_s"] * 1000.0 for r in runs])
        ok = sum(bool(r["success"]) for r in runs)
        med = float(np.median(ms))
        medians[key] = med
        rows.append(
            "| {} | {}/{} | {:.1f} | {:.1f} | {:.2f} | {:.0f} | {:.0f} |".format(
                label,
                ok,
                len(runs),
                med,
                float(np.percentile(ms, 90)),
                statistics.mean(r["rollouts"] for r in runs),
                statistics.mean(r["rollout_steps"] for r in runs),
                statistics.mean(r["sim_steps"] for r in runs),
            )
        )
    print(f"Scene `{meta['scene']}`, seeds {meta['first_seed']}..{meta['last_seed']}, one run "
          f"interleaved by seed (2 threads, 1 thread, Python for each seed); {meta['host']}.")
    print(f"contact-rrt {meta['rust_commit']} on MuJoCo {meta['rust_mujoco']}; Python "
          f"{meta['python']}, mujoco {meta['py_mujoco']}, RRT: {meta['py_rrt']}.")
    print()
    print("| planner | success | median ms | p90 ms | rollouts/plan | rollout steps/plan | "
          "verification steps/plan |")
    print("|---|---|---|---|---|---|---|")
    print("\n".join(rows))
    print()
    print("Plan time is each planner's own `timings.total_s` (scene loading excluded), over "
          "every seed, successful or not; p90 by linear interpolation. Steps per plan are "
          "means; verification steps are those of the last whole-plan simulation.")
    if "python" in medians:
        print()
        for key, label in [("rust2", "2 threads"), ("rust1", "1 thread")]:
            if key in medians:
                print(f"- Python / contact-rrt {label}, ratio of medians: "
                      f"**{medians['python'] / medians[key]:.2f}x**")


if __name__ == "__main__":
    main()
