#!/usr/bin/env bash
# Same-run speed comparison of contact-rrt against the Python baseline
# (benches/python/baseline.py, README.md beside this file).
#
#   bash benches/python/run.sh [N] [SCENE]
#
# N seeds (default 50, seeds 0..N-1), SCENE default models/pendulum_shelf.xml (the Python
# baseline implements direct actuation only: the UR5 scene, which uses IK, is refused).
# For each seed in turn: contact-rrt --threads 2, contact-rrt --threads 1, the Python
# baseline; then a Markdown table and the ratios of the medians. Results go to
# target/python-bench/<UTC time>/ (one JSON per plan, table.md).
#
# Environment: PYTHON (default python3) for the venv, and the pinned versions below.
set -euo pipefail

N=${1:-50}
SCENE=${2:-models/pendulum_shelf.xml}
MUJOCO_PY=${MUJOCO_PY:-3.3.7}
NUMPY_PY=${NUMPY_PY:-2.4.6}
SCIPY_PY=${SCIPY_PY:-1.17.1}
OMPL_PY=${OMPL_PY:-2.0.1}
PYTHON=${PYTHON:-python3}

ROOT=$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)
cd "$ROOT"
HERE=benches/python
VENV=target/python-venv

if ! [[ $N =~ ^[1-9][0-9]*$ ]]; then
    echo "run.sh: N must be a positive whole number, got '$N'" >&2
    exit 2
fi
if [ ! -f "$SCENE" ]; then
    echo "run.sh: no scene file $SCENE" >&2
    exit 2
fi

# 1. The venv and the pinned packages from PyPI.
if [ ! -x "$VENV/bin/python" ]; then
    if ! "$PYTHON" -m venv "$VENV" 2>/dev/null; then
        echo "run.sh: $PYTHON -m venv failed; installing python3-venv" >&2
        rm -rf "$VENV"
        apt-get update -qq
        DEBIAN_FRONTEND=noninteractive apt-get install -y -qq python3-venv >/dev/null
        "$PYTHON" -m venv "$VENV"
    fi
fi
PY=$VENV/bin/python
"$PY" -m pip install -q "mujoco==$MUJOCO_PY" "numpy==$NUMPY_PY" "scipy==$SCIPY_PY"
if "$PY" -m pip install -q "ompl==$OMPL_PY"; then
    RRT=ompl
else
    echo "run.sh: ompl==$OMPL_PY does not install for this Python; the baseline uses its plain RRT" >&2
    RRT=plain
fi
if [ "$RRT" = ompl ] && ! "$PY" -c 'import ompl.geometric' 2>/dev/null; then
    echo "run.sh: ompl installed but does not import; the baseline uses its plain RRT" >&2
    RRT=plain
fi

# 2. The scene must be one the baseline implements (before anything is built).
"$PY" "$HERE/baseline.py" "$SCENE" --check --rrt "$RRT" >&2

# 3. contact-rrt in release.
cargo build --release --quiet
BIN=target/release/contact-rrt

# 4. One run, interleaved by seed.
OUT=target/python-bench/$(date -u +%Y%m%dT%H%M%SZ)
mkdir -p "$OUT"
one() { # one FILE CMD...: runs a plan; exit 1 (no plan) is a result, anything else an error
    local file=$1 rc=0
    shift
    "$@" >"$file" 2>>"$OUT/stderr.log" || rc=$?
    if [ "$rc" -gt 1 ]; then
        echo "run.sh: '$*' exited $rc (see $OUT/stderr.log)" >&2
        exit "$rc"
    fi
}
for ((s = 0; s < N; s++)); do
    if [ -t 2 ]; then
        printf '\rseed %d/%d' "$((s + 1))" "$N" >&2
    elif (((s + 1) % 10 == 0 || s + 1 == N)); then
        echo "seed $((s + 1))/$N" >&2
    fi
    one "$OUT/rust2-$s.json" "$BIN" plan "$SCENE" --seed "$s" --threads 2 --json
    one "$OUT/rust1-$s.json" "$BIN" plan "$SCENE" --seed "$s" --threads 1 --json
    one "$OUT/python-$s.json" "$PY" "$HERE/baseline.py" "$SCENE" --seed "$s" --rrt "$RRT"
done
[ -t 2 ] && echo >&2

# 5. The table.
RUST_MJ=$("$PY" -c 'import json,sys; print(json.load(open(sys.argv[1]))["mujoco_version"])' "$OUT/rust1-0.json")
RUST_COMMIT=$(git rev-parse --short HEAD 2>/dev/null || echo unknown)
DIRTY=$(git status --porcelain --untracked-files=no 2>/dev/null | grep -q . && echo "+dirty" || true)
"$PY" - "$OUT/meta.json" <<EOF
import json, sys, platform, os
import mujoco
rrt = "$RRT"
if rrt == "ompl":
    import importlib.metadata
    rrt = "OMPL " + importlib.metadata.version("ompl") + " (PyPI) RRT"
else:
    rrt = "plain numpy/scipy RRT (no OMPL)"
json.dump(dict(
    scene="$SCENE", first_seed=0, last_seed=$N - 1,
    host=f"{os.cpu_count()} cores, " + next((l.split(":", 1)[1].strip() for l in open("/proc/cpuinfo") if l.startswith("model name")), platform.machine()),
    rust_commit="$RUST_COMMIT$DIRTY", rust_mujoco="$RUST_MJ",
    python=platform.python_version(), py_mujoco=mujoco.__version__, py_rrt=rrt,
), open(sys.argv[1], "w"))
EOF
"$PY" "$HERE/summarize.py" "$OUT" | tee "$OUT/table.md"
echo >&2
echo "(every plan's JSON and table.md: $OUT)" >&2
