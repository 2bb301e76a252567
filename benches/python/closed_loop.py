"""The closed loop's targets (issue 35; docs/closed-loop.md, "Measured"): for each world,
seeds 0..N-1 executed with `contact-rrt execute --json` (2 threads, latency as measured),
closed loop against the first plan open loop in the same world, and the replans' measured
wall-clock time (median and p95 over all replans of the world).

Usage: python benches/python/closed_loop.py [N] [BIN]   (N default 8)
"""
import json
import statistics
import subprocess
import sys

N = int(sys.argv[1]) if len(sys.argv) > 1 else 8
BIN = sys.argv[2] if len(sys.argv) > 2 else "target/release/contact-rrt"
WORLDS = [
    ("models/pendulum_shelf.xml", "models/worlds/pendulum_shelf_low4.xml"),
    ("models/pendulum_shelf.xml", "models/worlds/pendulum_shelf_high4.xml"),
    ("models/ur5_paper_shelf.xml", "models/worlds/ur5_shelf_low4.xml"),
    ("models/ur5_paper_shelf.xml", "models/worlds/ur5_shelf_low6.xml"),
    ("models/ur5_paper_shelf.xml", "models/worlds/ur5_friction10.xml"),
]


def quantile(xs, q):
    xs = sorted(xs)
    return xs[round(q * (len(xs) - 1))] if xs else float("nan")


print("| world | closed loop | open loop | replans | replan wall median / p95 (ms) | median motion closed / open (s) | mean tip error closed (mm) |")
print("|---|---|---|---|---|---|---|")
for scene, world in WORLDS:
    runs = []
    for seed in range(N):
        r = subprocess.run(
            [BIN, "execute", scene, "--world", world, "--seed", str(seed), "--threads", "2",
             "--time-limit", "60", "--json"],
            capture_output=True, text=True,
        )
        runs.append(json.loads(r.stdout))
    closed = [d["closed_loop"] for d in runs if d["closed_loop"]]
    opened = [d["open_loop"] for d in runs if d["open_loop"]]
    walls = [x["wall_s"] * 1e3 for d in runs for x in d["replans"]]
    print(
        f"| {world.split('/')[-1]} | {sum(c['success'] for c in closed)}/{N} "
        f"| {sum(o['success'] for o in opened)}/{N} | {len(walls)} "
        f"| {statistics.median(walls) if walls else 0:.0f} / {quantile(walls, 0.95):.0f} "
        f"| {statistics.median(c['duration_s'] for c in closed):.2f} / "
        f"{statistics.median(o['duration_s'] for o in opened):.2f} "
        f"| {statistics.mean(c['tip_error_m'] for c in closed) * 1e3:.1f} |"
    )
