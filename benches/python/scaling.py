"""Plan time and plans per second against the thread count, quiet and beside a busy
process (issue 27's scaling benchmark).

python3 benches/python/scaling.py BIN[,BIN...] SCENE TRIALS [THREADS ...]

For each load (quiet, then one busy process: a pure-Python spin loop started here) and
each thread count (default 1, 2 and all cores), interleaved in rounds so that drift in
the machine's speed hits every setting alike, it runs `BIN bench SCENE --method
underactuated --trials TRIALS --threads T --json` and prints the median and p90 plan time
and the plans per second (trials over the bench's wall time), then each setting's median
over the rounds and its ratio to one thread (the median over rounds of the ratio within a
round, where the runs are next to each other in time). Environment: ROUNDS (3), ROBUST (ensemble
sizes, e.g. "0,4": each row's ratio is then also given to the nominal median of its build
and thread count), SEED (the first seed, 0), LOADS ("quiet,one busy process"). Several binaries (comma-separated: an old
build beside the new one) are interleaved in the same rounds, each row named by its
binary and compared with its own one-thread median.
"""
import json
import multiprocessing
import os
import statistics
import subprocess
import sys
import time

ROUNDS = int(os.environ.get("ROUNDS", "3"))
# Ensemble sizes to run (0: nominal), and the first seed (held-out seeds: 1000).
ROBUST = [int(k) for k in os.environ.get("ROBUST", "0").split(",")]
SEED = os.environ.get("SEED", "0")
LOADS = os.environ.get("LOADS", "quiet,one busy process").split(",")


def spin():
    while True:
        pass


def bench(binary, scene, trials, threads, robust=0):
    t0 = time.perf_counter()
    r = subprocess.run(
        [binary, "bench", scene, "--method", "underactuated", "--trials", str(trials),
         "--threads", str(threads), "--robust", str(robust), "--seed", SEED, "--json"],
        capture_output=True, text=True, check=True,
    )
    wall = time.perf_counter() - t0
    s = json.loads(r.stdout)["summary"][0]
    return s["median_time_s"], s["p90_time_s"], trials / wall, s["successes"]


def main():
    binaries, scene, trials = sys.argv[1].split(","), sys.argv[2], int(sys.argv[3])
    threads = [int(t) for t in sys.argv[4:]] or sorted({1, 2, os.cpu_count() or 1})
    print("| load | build | K | threads | median (ms) | p90 (ms) | plans/s | success "
          "| median / 1 thread | median / nominal |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    for load in LOADS:
        busy = None
        if load != "quiet":
            busy = multiprocessing.Process(target=spin, daemon=True)
            busy.start()
            time.sleep(0.5)
        keys = [(b, k, t) for b in binaries for k in ROBUST for t in threads]
        runs = {key: [] for key in keys}
        for _ in range(ROUNDS):
            for b, k, t in keys:
                runs[b, k, t].append(bench(b, scene, trials, t, k))
        if busy:
            busy.terminate()
        med = {key: statistics.median(r[0] for r in rs) for key, rs in runs.items()}
        for b, k, t in keys:
            rs = runs[b, k, t]
            p90 = statistics.median(r[1] for r in rs)
            rate = statistics.median(r[2] for r in rs)
            ok = min(r[3] for r in rs)
            m = med[b, k, t]
            # Ratios within each round (runs next to each other), then their median: the
            # host's drift between rounds cancels.
            def paired(other):
                return statistics.median(r[0] / o[0] for r, o in zip(rs, runs[other]))
            nominal = f"{paired((b, 0, t)):.2f}" if 0 in ROBUST else "-"
            print(f"| {load} | {os.path.basename(b)} | {k} | {t} | {1e3 * m:.2f} | {1e3 * p90:.2f} "
                  f"| {rate:.1f} | {ok}/{trials} | {paired((b, k, threads[0])):.2f} | {nominal} |",
                  flush=True)


if __name__ == "__main__":
    main()
