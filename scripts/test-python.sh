#!/usr/bin/env bash
# The Python package's tests (python/tests, pytest on real MuJoCo), run by the README's test
# command after `cargo test --release`: a virtual environment in target/python-venv (or
# $CONTACT_RRT_VENV) with maturin, numpy, pytest, PyPI's mujoco (to test the package beside
# it) and ray (python/tests/test_sweep.py's local 2-worker cluster), the package built and
# installed from ./python, the CLI release binary the tests compare with.
set -euo pipefail
cd "$(dirname "$0")/.."
VENV="${CONTACT_RRT_VENV:-target/python-venv}"
case "$VENV" in /*) ;; *) VENV="$PWD/$VENV" ;; esac
if [ ! -x "$VENV/bin/python" ]; then
  python3 -m venv "$VENV" || {
    echo "error: python3 -m venv failed: install python3-venv (apt-get install -y python3-venv)" >&2
    exit 2
  }
fi
PY="$VENV/bin/python"
# maturin's build backend runs the maturin command of the environment.
export PATH="$VENV/bin:$PATH"
# --no-compile: no bytecode for the thousands of modules installed (ray's most of all), a
# third of the installs' time; Python compiles what the tests import, once.
PIP=("$PY" -m pip install -q --disable-pip-version-check --no-compile)
"${PIP[@]}" maturin
# The test tools install while the package builds (maturin, then cargo: about a minute,
# most of it compiling pyo3 and the extension module), which needs none of them. The two
# pips write disjoint packages (the build installs the package alone: --no-deps).
"${PIP[@]}" numpy pytest mujoco ray &
tools=$!
trap 'kill "$tools" 2>/dev/null || true' EXIT
# Built through maturin with the build tools just installed (no isolated build env).
"${PIP[@]}" --no-build-isolation --force-reinstall --no-deps ./python
wait "$tools"
trap - EXIT
# The CLI the tests compare with (already built by `cargo test --release`).
if [ -z "${CONTACT_RRT_BIN:-}" ]; then
  cargo build --release --quiet --bin contact-rrt
  export CONTACT_RRT_BIN="$PWD/target/release/contact-rrt"
fi
"$PY" -m pytest python/tests -q -p no:cacheprovider
