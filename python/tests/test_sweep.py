"""`contact_rrt.sweep` on a local Ray cluster of 2 workers: the same trials as the CLI's
serial bench and robustness runs, plan for plan (timings aside). Skipped without Ray."""

import importlib
import json

import pytest

import contact_rrt
from test_package import PENDULUM, cli
from test_runs import bench_untimed, robustness_untimed

ray = pytest.importorskip("ray")


@pytest.fixture(scope="module")
def cluster():
    ray.init(num_cpus=2, include_dashboard=False)
    try:
        yield
    finally:
        ray.shutdown()


def untimed_trials(report):
    return [{k: v for k, v in t.items() if k not in ("time_s", "timings")} for t in report["trials"]]


def test_sweep_equals_the_serial_cli_bench(cluster):
    r = cli("bench", PENDULUM, "--trials", "3", "--json")
    assert r.returncode == 0, r.stderr
    expected = json.loads(r.stdout)
    report = contact_rrt.sweep(PENDULUM, 3, methods="both")
    got, want = untimed_trials(report), untimed_trials(expected)
    assert len(got) == len(want) == 6
    for g, w in zip(got, want):
        assert (g["method"], g["seed"]) == (w["method"], w["seed"])
        assert g["success"] == w["success"]
        assert g["tip_error_m"] == w["tip_error_m"]
        assert g["rollouts"] == w["rollouts"]
        assert (g["rollout_steps"], g["phase_steps"]) == (w["rollout_steps"], w["phase_steps"])
        assert g == w
    # The summaries too, computed by the same code.
    assert bench_untimed(report) == bench_untimed(expected)
    assert report["threads"] == 1
    stats = importlib.import_module("contact_rrt.sweep").last_stats
    assert stats["tasks"] == 6
    # Each worker loaded the scene once, whatever number of its tasks it ran.
    assert all(n == 1 for per in stats["scene_loads"].values() for n in per.values())


def test_sweep_of_seeds_and_one_method(cluster):
    expected = contact_rrt.bench(PENDULUM, trials=2, seed=4, method="baseline")
    report = contact_rrt.sweep(PENDULUM, [5, 4], methods=["baseline"])
    assert bench_untimed(report) == bench_untimed(expected)


def test_sweep_with_cells_equals_the_serial_cli_robustness(cluster):
    r = cli("robustness", PENDULUM, "--seeds", "2", "--json")
    assert r.returncode == 0, r.stderr
    reports = contact_rrt.sweep(PENDULUM, 2, cells=True)
    assert robustness_untimed(reports) == robustness_untimed(json.loads(r.stdout))


def test_sweep_of_a_suite(cluster):
    expected = contact_rrt.bench([PENDULUM, PENDULUM], trials=1)
    reports = contact_rrt.sweep([PENDULUM, PENDULUM], 1)
    assert isinstance(reports, list) and len(reports) == 2
    assert [bench_untimed(r) for r in reports] == [bench_untimed(r) for r in expected]


def test_sweep_passes_bad_input_on(cluster):
    with pytest.raises(TypeError, match="threads"):
        contact_rrt.sweep(PENDULUM, 2, threads=2)
    with pytest.raises(contact_rrt.SceneError) as serial:
        contact_rrt.bench(PENDULUM, trials=1, max_verifications=0)
    with pytest.raises(contact_rrt.SceneError) as swept:
        contact_rrt.sweep(PENDULUM, 1, max_verifications=0)
    assert str(swept.value) == str(serial.value)


def test_sweep_runs_a_group_of_peers(cluster):
    expected = contact_rrt.bench(PENDULUM, trials=2, method="kinodynamic", threads=1)
    report = contact_rrt.sweep(PENDULUM, 2, methods="kinodynamic")
    assert [s["method"] for s in report["summary"]] == ["kino_rrt", "sst"]
    assert bench_untimed(report) == bench_untimed(expected)


def test_scenes_plans_and_no_plan_cross_a_task_boundary(cluster):
    # Defined here, so that Ray pickles it by value (the workers cannot import tests).
    def plan_in_a_task(scene, time_limit):
        return scene.plan(seed=0, threads=1, time_limit=time_limit)

    task = ray.remote(num_cpus=1)(plan_in_a_task)
    scene = contact_rrt.Scene(PENDULUM)
    plan = ray.get(task.remote(scene, 60.0))
    local = scene.plan(seed=0, threads=1)
    untimed = lambda p: {k: v for k, v in p.report.items() if k != "timings"}  # noqa: E731
    assert untimed(plan) == untimed(local)
    with pytest.raises(contact_rrt.NoPlan) as e:
        ray.get(task.remote(scene, 1e-9))
    assert "time limit" in e.value.reason
    assert e.value.plan.success is False
