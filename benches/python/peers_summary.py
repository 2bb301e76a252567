"""Markdown tables of benches/peers_table.sh's run (docs/benchmarks.md, "The peers").

python3 benches/python/peers_summary.py OUT_DIR
"""
import json
import sys
from pathlib import Path

SHORT = {
    "underactuated": "ours", "baseline": "baseline", "predictive_sampling": "PS",
    "cem": "CEM", "mppi": "MPPI", "cem_pinned": "CEM pinned", "kino_rrt": "kino RRT",
    "sst": "SST",
}
PEERS = ["predictive_sampling", "cem", "mppi", "cem_pinned", "kino_rrt", "sst"]


def best_peer(summary):
    """The peer with the most successes, then the lowest median time."""
    peers = [s for s in summary if s["method"] in PEERS and s["successes"] > 0]
    return min(peers, key=lambda s: (-s["successes"], s["median_time_s"]), default=None)


def scene_table(name, report):
    print(f"\n{name} ({report['summary'][0]['total']} seeds):\n")
    print("| method | success | flown on path | median (ms) | p90 (ms) | median steps/plan | mean tip error (mm) | median motion (s) | median path (m) | median peak speed (m/s) |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    for s in report["summary"]:
        num = lambda v, f: "-" if v is None or v != v else f.format(v)
        on_path = s["successes"] - s["flown_off_path"]
        print(f"| {s['method']} | {s['successes']}/{s['total']} | {on_path}/{s['total']} | {1e3 * s['median_time_s']:.1f} | "
              f"{1e3 * s['p90_time_s']:.1f} | {s['median_steps']:.2e} | {num(1e3 * s['mean_tip_error_m'], '{:.1f}')} | "
              f"{num(s['median_motion_s'], '{:.1f}')} | {num(s['median_path_m'], '{:.2f}')} | {num(s['median_flown_peak_speed_mps'], '{:.2f}')} |")
    ours = next(s for s in report["summary"] if s["method"] == "underactuated")
    b = best_peer(report["summary"])
    if b:
        print(f"\nBest peer: {b['method']} ({b['successes']}/{b['total']}); its median time over ours "
              f"{b['median_time_s'] / ours['median_time_s']:.1f}x, its median steps over ours "
              f"{b['median_steps'] / ours['median_steps']:.1f}x.")


def suite_table(reports):
    print("\nThe suite (5 seeds each; success, median ms, and how many verified plans flew off their path):\n")
    print("| scene | " + " | ".join(SHORT[m] for m in ["underactuated"] + PEERS) + " | best peer / ours: time, steps |")
    print("|---|" + "---|" * (len(PEERS) + 2))
    for r in reports:
        by = {s["method"]: s for s in r["summary"]}
        cells = []
        for m in ["underactuated"] + PEERS:
            s = by[m]
            cells.append(f"{s['successes']}/{s['total']}" + (f" {1e3 * s['median_time_s']:.0f}" if s["successes"] else "")
                         + (f" ({s['flown_off_path']} off)" if s["flown_off_path"] else ""))
        b, ours = best_peer(r["summary"]), by["underactuated"]
        ratio = (f"{b['median_time_s'] / ours['median_time_s']:.1f}x, {b['median_steps'] / ours['median_steps']:.1f}x ({SHORT[b['method']]})"
                 if b and ours["successes"] else "-")
        print(f"| {Path(r['scene']).stem} | " + " | ".join(cells) + f" | {ratio} |")


def main():
    out = Path(sys.argv[1])
    for name, label in [("pendulum", "Pendulum"), ("ur5", "UR5 strip"), ("gantry", "3-D gantry"), ("ur5_3d", "UR5 3-D")]:
        scene_table(label, json.loads((out / name / "bench.json").read_text()))
    suite_table(json.loads((out / "suite" / "bench.json").read_text()))


if __name__ == "__main__":
    main()
