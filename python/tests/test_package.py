"""The Python package on real MuJoCo: the same plans, reports, files and messages as the
command line (the binary at $CONTACT_RRT_BIN, or target/release/contact-rrt)."""

import json
import os
import re
import subprocess
import sys
import threading
import time
from pathlib import Path

import numpy as np
import pytest

import contact_rrt

ROOT = Path(__file__).resolve().parents[2]
PENDULUM = str(ROOT / "models" / "pendulum_shelf.xml")


def cli_bin():
    path = os.environ.get("CONTACT_RRT_BIN") or str(ROOT / "target" / "release" / "contact-rrt")
    if not Path(path).is_file():
        pytest.fail(f"no CLI binary at {path} (cargo build --release, or set CONTACT_RRT_BIN)")
    return path


def cli(*args):
    return subprocess.run([cli_bin(), *args], capture_output=True, text=True, timeout=300)


def without_timings(report):
    return {k: v for k, v in report.items() if k != "timings"}


@pytest.fixture(scope="module")
def scene():
    return contact_rrt.Scene(PENDULUM)


@pytest.fixture(scope="module")
def plan(scene):
    return scene.plan(seed=0)


@pytest.fixture(scope="module")
def cli_set(tmp_path_factory):
    out = tmp_path_factory.mktemp("cli") / "out"
    r = cli("plan", PENDULUM, "--seed", "0", "--out", str(out))
    assert r.returncode == 0, r.stderr
    return out


def test_plan_matches_the_cli(plan, cli_set):
    expected = json.loads((cli_set / "plan.json").read_text())
    assert plan.success and expected["success"]
    assert plan.tip_error_m == expected["tip_error_m"]
    assert plan.sim_steps == expected["sim_steps"]
    assert without_timings(plan.report) == without_timings(expected)
    rows = np.loadtxt(cli_set / "trajectory.csv", delimiter=",", skiprows=1, ndmin=2)
    assert len(rows) == len(plan.t) == expected["sim_steps"]
    np.testing.assert_array_equal(rows[:, 1], plan.t)
    np.testing.assert_array_equal(rows[:, 2:4], plan.ctrl)
    np.testing.assert_array_equal(rows[:, 4:6], plan.tip)


def test_attributes_and_arrays(scene, plan):
    report = plan.report
    assert isinstance(report, dict)
    assert plan.report is not report  # a new dict each time
    for key, value in report.items():
        assert getattr(plan, key) == value
    assert json.loads(plan.json) == report
    n, nu, d = report["sim_steps"], len(scene.actuator_names), scene.dim
    assert (nu, d) == (2, 2)
    assert plan.t.shape == (n,)
    assert plan.ctrl.shape == (n, nu)
    assert plan.tip.shape == (n, d)
    assert plan.x_a.shape == (n, d)
    assert plan.t.dtype == np.float64
    assert np.all(np.diff(plan.t) > 0)
    np.testing.assert_allclose(plan.tip[-1], plan.final_tip)
    np.testing.assert_allclose(plan.x_a[-1], plan.final_base)
    with pytest.raises(AttributeError):
        plan.no_such_field
    assert "tip_error_m" in dir(plan)


def test_qpos_and_qvel_are_the_verifying_simulations_states(plan):
    mujoco = pytest.importorskip("mujoco")
    n = plan.sim_steps
    assert plan.qpos.shape == (n, 3) and plan.qvel.shape == (n, 3)
    np.testing.assert_array_equal(plan.qpos, plan.qpos)  # replayed once, kept
    # Kinematics from each state gives back the recorded tip, in PyPI's mujoco too.
    m = mujoco.MjModel.from_xml_path(PENDULUM)
    d = mujoco.MjData(m)
    for k in (0, n // 2, n - 1):
        d.qpos[:] = plan.qpos[k]
        mujoco.mj_kinematics(m, d)
        np.testing.assert_allclose(d.site(plan.tip_site).xpos[[0, 2]], plan.tip[k], atol=1e-9)
    # At rest at the end.
    assert np.abs(plan.qvel[-1]).max() <= 0.01


def test_save_writes_the_cli_set(plan, cli_set, tmp_path):
    out = tmp_path / "py"
    plan.save(out)
    names = sorted(p.name for p in out.iterdir())
    assert names == ["manifest.json", "plan.json", "plan.svg", "trajectory.csv"]
    saved = json.loads((out / "plan.json").read_text())
    assert saved == plan.report
    assert without_timings(saved) == without_timings(json.loads((cli_set / "plan.json").read_text()))
    assert (out / "trajectory.csv").read_bytes() == (cli_set / "trajectory.csv").read_bytes()
    manifest = json.loads((out / "manifest.json").read_text())
    assert manifest["command"] == "plan"
    assert [f["name"] for f in manifest["files"]] == ["plan.json", "trajectory.csv", "plan.svg"]
    # Saving again replaces the package's own set; another command's set is refused.
    plan.save(out)
    manifest["command"] = "bench"
    (out / "manifest.json").write_text(json.dumps(manifest))
    with pytest.raises(OSError, match="cannot write into"):
        plan.save(out)
    plan.save(out, force=True)


def test_bad_file_raises_scene_error_with_the_cli_message(tmp_path):
    bad = tmp_path / "bad.xml"
    bad.write_text("<mujoco><worldbody><geom type='nonsense'/></worldbody></mujoco>")
    with pytest.raises(contact_rrt.SceneError) as e:
        contact_rrt.Scene(str(bad))
    assert isinstance(e.value, ValueError)
    r = cli("plan", str(bad))
    assert r.returncode == 2
    assert r.stderr.strip() == f"error: {e.value}"
    assert "\n" not in str(e.value)


def python_terms(line):
    """A CLI error line as the package words it: each quoted flag ('--time-limit
    <TIME_LIMIT>') named as its keyword argument ('time_limit')."""
    return re.sub(
        r"'--([a-z0-9-]+)(?:[ =][^']*)?'", lambda m: "'" + m[1].replace("-", "_") + "'", line
    )


def test_bad_option_raises_scene_error_with_the_cli_message(scene):
    with pytest.raises(contact_rrt.SceneError) as e:
        contact_rrt.Scene(PENDULUM, tolerance=-1)
    r = cli("plan", PENDULUM, "--tolerance=-1")
    assert r.returncode == 2
    assert python_terms(r.stderr.strip()) == f"error: {e.value} (see --help)"
    assert "'tolerance'" in str(e.value) and "--" not in str(e.value)
    with pytest.raises(contact_rrt.SceneError, match="'time_limit'"):
        scene.plan(time_limit=float("nan"))
    with pytest.raises(TypeError, match="unexpected keyword"):
        scene.plan(out="x")


def test_overrides_are_the_cli_flags(tmp_path):
    goal = contact_rrt.Scene(PENDULUM).plan(seed=0).goal_tip
    moved = contact_rrt.Scene(PENDULUM, goal=(goal[0], goal[1]), tolerance=0.05)
    report = moved.plan(seed=0, threads=1).report
    assert report["goal_tip"] == goal
    assert report["tolerance_m"] == 0.05


def test_impossible_time_limit_raises_no_plan(scene, tmp_path):
    with pytest.raises(contact_rrt.NoPlan) as e:
        scene.plan(seed=0, time_limit=1e-9)
    err = e.value
    assert "time limit" in err.reason
    assert str(err) == err.reason
    assert err.report["success"] is False
    assert err.report["failure"] == err.reason
    assert err.plan.success is False
    err.plan.save(tmp_path / "failed")
    assert (tmp_path / "failed" / "plan.json").is_file()


def test_the_gil_is_released_while_planning(scene):
    gaps, done = [], threading.Event()

    def tick():
        last = time.perf_counter()
        while not done.is_set():
            time.sleep(0.001)
            now = time.perf_counter()
            gaps.append(now - last)
            last = now

    ticker = threading.Thread(target=tick)
    ticker.start()
    started = time.perf_counter()
    for seed in range(3):
        scene.plan(seed=seed, robust=2)
    took = time.perf_counter() - started
    done.set()
    ticker.join()
    # Holding the GIL, one plan would stop the ticker for all of its time.
    assert len(gaps) > 10
    assert max(gaps) < max(0.5 * took / 3, 0.05), (max(gaps), took)


@pytest.mark.parametrize("first", ["mujoco", "contact_rrt"])
def test_beside_pypi_mujoco_in_one_process(first):
    second = "contact_rrt" if first == "mujoco" else "mujoco"
    code = f"import {first}\nimport {second}\n" + """
assert not mujoco.__version__.startswith("2."), mujoco.__version__
plan = contact_rrt.Scene(%r).plan(seed=0)
assert plan.success and plan.mujoco_version.startswith("2.2"), plan.mujoco_version
m = mujoco.MjModel.from_xml_path(%r)
d = mujoco.MjData(m)
for _ in range(10):
    mujoco.mj_step(m, d)
print("ok", mujoco.__version__, contact_rrt.MUJOCO_VERSION)
""" % (PENDULUM, PENDULUM)
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stderr
    assert r.stdout.startswith("ok ")


def test_concurrent_plans_are_the_sequential_ones(scene):
    sequential = {s: without_timings(scene.plan(seed=s).report) for s in range(3)}
    concurrent = {}

    def run(seed):
        concurrent[seed] = without_timings(scene.plan(seed=seed).report)

    threads = [threading.Thread(target=run, args=(s,)) for s in range(3)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert concurrent == sequential


UR5 = str(ROOT / "models" / "ur5_paper_shelf.xml")

# A UR5 plan whose rollouts never get within this tolerance runs to its cap of 320
# rollouts, about 10 s on one core; Ctrl-C half a second in must end it long before.
CTRL_C = """
import os, signal, threading, time, contact_rrt
# A shell that starts a job in the background ignores SIGINT for it, and Python then keeps
# it ignored: install the handler a terminal gives.
signal.signal(signal.SIGINT, signal.default_int_handler)
slow = contact_rrt.Scene(%r, tolerance=0.0025)
def run(call):
    threading.Timer(0.5, os.kill, (os.getpid(), signal.SIGINT)).start()
    started = time.perf_counter()
    try:
        call()
    except KeyboardInterrupt:
        return time.perf_counter() - started
    raise SystemExit("not interrupted")
alone = run(lambda: slow.plan(seed=0, threads=1, max_rollouts=320))
full = time.perf_counter()
try:
    slow.plan(seed=0, threads=1, time_limit=60, max_rollouts=320)
except contact_rrt.NoPlan as e:
    assert "rollout cap of 320" in e.reason, e.reason
full = time.perf_counter() - full
swept = run(lambda: contact_rrt.bench(%r, trials=1000, method="underactuated", threads=1))
ok = contact_rrt.Scene(%r).plan(seed=0)
print(alone, full, swept, ok.success)
"""


def test_ctrl_c_stops_a_plan_and_a_bench():
    code = CTRL_C % (UR5, PENDULUM, PENDULUM)
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stderr
    alone, full, swept, ok = r.stdout.split()
    # The interrupted plan ends within a small part of the whole one; the flags are
    # cleared for the next call, which plans.
    assert float(alone) < 0.5 + 0.25 * float(full), r.stdout
    assert float(swept) < 0.5 + 0.25 * float(full), r.stdout
    assert ok == "True"
