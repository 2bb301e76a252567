"""The careless user's battery (issue 36), Python half: arguments are values, never
flags, and errors name them as Python does; seeds past 2^64 and empty runs are refused
before any work (before Ray starts); Scene, Plan, NoPlan and SceneError pickle; a plan
never saves over its own scene; Ctrl-C stops a multi-method bench or a robustness run
between trials. The CLI half is tests/suite/careless_user.rs."""

import pickle
import shutil
import subprocess
import sys

import numpy as np
import pytest

import contact_rrt
from test_package import PENDULUM, without_timings


def test_paths_are_values_never_flags():
    for path in ("--help", "-x.xml", "--seed=3"):
        with pytest.raises(contact_rrt.SceneError) as e:
            contact_rrt.Scene(path)
        assert f"cannot load {path}: no such file" in str(e.value), e.value
        with pytest.raises(contact_rrt.SceneError, match="no such file"):
            contact_rrt.bench(path, trials=1)
    with pytest.raises(contact_rrt.SceneError) as e:
        contact_rrt.bench([], trials=1)
    assert "'scenes'" in str(e.value) and "<SCENES>" not in str(e.value), e.value


def test_errors_name_the_keyword_argument():
    scene = contact_rrt.Scene(PENDULUM)
    cases = [
        (lambda: contact_rrt.Scene(PENDULUM, tolerance=-1), "'tolerance'", "--tolerance"),
        (lambda: scene.plan(seed=-1), "'seed'", "--seed"),
        (
            lambda: scene.plan(time_limit="--help"),
            "invalid value '--help' for 'time_limit'",
            "--time-limit",
        ),
        (lambda: scene.plan(max_verifications=0), "'max_verifications'", "--max-verifications"),
        (lambda: contact_rrt.bench(PENDULUM, trials=0), "'trials'", "--trials"),
        (lambda: contact_rrt.robustness(PENDULUM, seeds=100001), "'seeds'", "--seeds"),
    ]
    for call, name, flag in cases:
        with pytest.raises(contact_rrt.SceneError) as e:
            call()
        message = str(e.value)
        assert name in message, message
        # Not the CLI's flag, nor its value name (<SEED>).
        assert flag not in message and "<" not in message, message


def test_seeds_past_2_64_and_empty_sweeps_are_refused_before_any_work():
    with pytest.raises(contact_rrt.SceneError, match="seed 18446744073709551615 with trials 2"):
        contact_rrt.bench(PENDULUM, trials=2, seed=2**64 - 1)
    with pytest.raises(contact_rrt.SceneError, match="with seeds 3 runs past"):
        contact_rrt.robustness(PENDULUM, seeds=3, seed=2**64 - 2)
    for seeds, error in [
        (0, contact_rrt.SceneError),
        (-5, contact_rrt.SceneError),
        ([], contact_rrt.SceneError),
        ([3, -1], contact_rrt.SceneError),
        (True, TypeError),
        ("3", TypeError),
    ]:
        with pytest.raises(error, match="seeds"):
            contact_rrt.sweep(PENDULUM, seeds)
    with pytest.raises(contact_rrt.SceneError, match="with seeds 2 runs past"):
        contact_rrt.sweep(PENDULUM, 2, seed=2**64 - 1)
    with pytest.raises(contact_rrt.SceneError, match="no such file"):
        contact_rrt.sweep("models/none.xml", 2)
    # Refused before Ray was started (when Ray is installed at all).
    ray = sys.modules.get("ray")
    assert ray is None or not ray.is_initialized()
    # The last sweep's statistics hang on the function the package exports.
    assert isinstance(contact_rrt.sweep.last_stats, dict)


def test_scene_plan_and_errors_pickle():
    scene = contact_rrt.Scene(PENDULUM, tolerance=0.05)
    again = pickle.loads(pickle.dumps(scene))
    assert again.path == scene.path and again.dim == 2
    plan = scene.plan(seed=1, threads=1)
    copy = pickle.loads(pickle.dumps(plan))
    assert copy.json == plan.json
    assert copy.report["tolerance_m"] == 0.05
    for name in ("t", "ctrl", "tip", "x_a", "qpos", "qvel"):
        assert np.array_equal(getattr(copy, name), getattr(plan, name)), name
    # Several plans of one scene pickle it once.
    plans = pickle.loads(pickle.dumps([plan, plan]))
    assert all(p.json == plan.json for p in plans)
    with pytest.raises(contact_rrt.NoPlan) as e:
        scene.plan(seed=0, time_limit=1e-9)
    err = pickle.loads(pickle.dumps(e.value))
    assert isinstance(err, contact_rrt.NoPlan)
    assert err.reason == e.value.reason and str(err) == str(e.value)
    assert err.report == e.value.report and err.plan.json == e.value.plan.json
    bad = pickle.loads(pickle.dumps(contact_rrt.SceneError("a message")))
    assert isinstance(bad, contact_rrt.SceneError) and str(bad) == "a message"


def test_a_plan_never_saves_over_its_scene(tmp_path):
    out = tmp_path / "out"
    out.mkdir()
    scene_file = out / "plan.json"
    shutil.copy(PENDULUM, scene_file)
    before = scene_file.read_bytes()
    plan = contact_rrt.Scene(str(scene_file)).plan(seed=0)
    with pytest.raises(OSError, match="is an input of `plan`"):
        plan.save(out, force=True)
    assert scene_file.read_bytes() == before
    plan.save(tmp_path / "elsewhere")
    saved = (tmp_path / "elsewhere" / "plan.json").read_text()
    assert without_timings(__import__("json").loads(saved)) == without_timings(plan.report)


# Ctrl-C half a second into runs that would take minutes: each stops between trials (or
# within one), long before its end.
CTRL_C_RUNS = """
import os, signal, threading, time, contact_rrt
signal.signal(signal.SIGINT, signal.default_int_handler)
def run(call):
    threading.Timer(0.5, os.kill, (os.getpid(), signal.SIGINT)).start()
    started = time.perf_counter()
    try:
        call()
    except KeyboardInterrupt:
        return time.perf_counter() - started
    raise SystemExit("not interrupted")
every = run(lambda: contact_rrt.bench(%r, trials=2000, method="all", threads=1))
held = run(lambda: contact_rrt.robustness(%r, seeds=2000, threads=1))
print(every, held)
"""


def test_ctrl_c_stops_every_method_of_a_bench_and_a_robustness_run():
    code = CTRL_C_RUNS % (PENDULUM, PENDULUM)
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stderr
    every, held = (float(v) for v in r.stdout.split())
    # 2000 trials of 8 methods, or 2000 seeds, take minutes; a stop takes a trial at most.
    assert every < 3.0 and held < 3.0, r.stdout
