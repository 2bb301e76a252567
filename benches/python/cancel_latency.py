"""How long Ctrl-C takes to stop a long run (issue 36): a 2000-trial `bench --method all`
on a scene, interrupted TRIES times at random moments (0.5 to 6 s in, seeded), in the
Python package (SIGINT -> KeyboardInterrupt) and in the CLI (SIGINT -> the process
exits). Prints each try's latency, the median and the worst.

    target/python-venv/bin/python benches/python/cancel_latency.py [SCENE] [TRIES]

Latency is from the signal to the KeyboardInterrupt caught (Python), or to the process's
exit as `wait` sees it (CLI). Needs the package installed (scripts/test-python.sh makes
target/python-venv) and target/release/contact-rrt.
"""

import os
import random
import signal
import statistics
import subprocess
import sys
import threading
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]


def python_try(scene, delay):
    """One interrupted Python bench: the latency, s."""
    import contact_rrt

    sent = {}

    def interrupt():
        sent["at"] = time.perf_counter()
        os.kill(os.getpid(), signal.SIGINT)

    threading.Timer(delay, interrupt).start()
    try:
        contact_rrt.bench(scene, trials=2000, method="all", threads=2)
    except KeyboardInterrupt:
        return time.perf_counter() - sent["at"]
    raise SystemExit("the bench ended before the interrupt")


def cli_try(scene, delay):
    """One interrupted CLI bench: the latency, s."""
    binary = os.environ.get("CONTACT_RRT_BIN") or str(ROOT / "target/release/contact-rrt")
    cmd = [binary, "bench", scene, "--trials", "2000", "--method", "all", "--threads", "2"]
    p = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    time.sleep(delay)
    sent = time.perf_counter()
    p.send_signal(signal.SIGINT)
    p.wait()
    return time.perf_counter() - sent


def main():
    signal.signal(signal.SIGINT, signal.default_int_handler)
    scene = sys.argv[1] if len(sys.argv) > 1 else str(ROOT / "models/ur5_paper_shelf.xml")
    tries = int(sys.argv[2]) if len(sys.argv) > 2 else 10
    rng = random.Random(0)
    delays = [rng.uniform(0.5, 6.0) for _ in range(tries)]
    for name, one in [("python", python_try), ("cli", cli_try)]:
        lat = [one(scene, d) for d in delays]
        shown = ", ".join(f"{1e3 * v:.1f}" for v in lat)
        print(
            f"{name}: {tries} tries on {Path(scene).name}: latency ms [{shown}]; "
            f"median {1e3 * statistics.median(lat):.1f}, worst {1e3 * max(lat):.1f}"
        )


if __name__ == "__main__":
    main()
