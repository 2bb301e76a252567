"""Plan time and plans per second against the thread count, quiet and beside a busy
process (issue 27's scaling benchmark).

python3 benches/python/scaling.py BIN[,BIN...] SCENE TRIALS [THREADS ...]

For each load (quiet, then one busy process: a pure-Python spin loop started here) and
each thread count (default 1, 2 and all cores), interleaved in rounds so that drift in
the machine's speed hits every setting alike, it runs `BIN bench SCENE --method
underactuated --trials TRIALS --threads T --json` and prints the median and p90 plan time
and the plans per second (trials over the bench's wall time), then each setting's median
over the rounds and its ratio to one thread. Several binaries (comma-separated: an old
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


def spin():
    while True:
        pass


def bench(binary, scene, trials, threads):
    t0 = time.perf_counter()
    r = subprocess.run(
        [binary, "bench", scene, "--method", "underactuated", "--trials", str(trials),
         "--threads", str(threads), "--json"],
        capture_output=True, text=True, check=True,
    )
    wall = time.perf_counter() - t0
    s = json.loads(r.stdout)["summary"][0]
    return s["median_time_s"], s["p90_time_s"], trials / wall, s["successes"]


def main():
    binaries, scene, trials = sys.argv[1].split(","), sys.argv[2], int(sys.argv[3])
    threads = [int(t) for t in sys.argv[4:]] or sorted({1, 2, os.cpu_count() or 1})
    print("| load | build | threads | median (ms) | p90 (ms) | plans/s | success | median / 1 thread |")
    print("|---|---|---|---|---|---|---|---|")
    for load in ("quiet", "one busy process"):
        busy = None
        if load != "quiet":
            busy = multiprocessing.Process(target=spin, daemon=True)
            busy.start()
            time.sleep(0.5)
        runs = {(b, t): [] for b in binaries for t in threads}
        for _ in range(ROUNDS):
            for b in binaries:
                for t in threads:
                    runs[b, t].append(bench(b, scene, trials, t))
        if busy:
            busy.terminate()
        for b in binaries:
            base = statistics.median(r[0] for r in runs[b, threads[0]])
            for t in threads:
                rs = runs[b, t]
                med = statistics.median(r[0] for r in rs)
                p90 = statistics.median(r[1] for r in rs)
                rate = statistics.median(r[2] for r in rs)
                ok = min(r[3] for r in rs)
                print(f"| {load} | {os.path.basename(b)} | {t} | {1e3 * med:.2f} | {1e3 * p90:.2f} "
                      f"| {rate:.1f} | {ok}/{trials} | {med / base:.2f} |", flush=True)


if __name__ == "__main__":
    main()
