"""`bench(...)`, `robustness(...)` and the reports rebuilt from per-trial records: equal to
the command line's JSON (the binary at $CONTACT_RRT_BIN), timings aside."""

import json
import sys

import pytest

import contact_rrt
from test_package import PENDULUM, cli, python_terms

# Fields of bench.json that measure time (everything else must be equal).
TRIAL_TIMES = ("time_s", "timings")
SUMMARY_TIMES = ("mean_time_s", "median_time_s", "p90_time_s", "median_phase_s", "rollout_steps_per_s")


def bench_untimed(report):
    return {
        "scene": report["scene"],
        "summary": [{k: v for k, v in s.items() if k not in SUMMARY_TIMES} for s in report["summary"]],
        "trials": [{k: v for k, v in t.items() if k not in TRIAL_TIMES} for t in report["trials"]],
    }


def robustness_untimed(reports):
    return [
        {
            **{k: v for k, v in m.items() if k not in ("median_time_s", "p90_time_s", "plans")},
            "plans": [{k: v for k, v in p.items() if k != "time_s"} for p in m["plans"]],
        }
        for m in reports
    ]


@pytest.fixture(scope="module")
def cli_bench():
    r = cli("bench", PENDULUM, "--trials", "3", "--json")
    assert r.returncode == 0, r.stderr
    return json.loads(r.stdout)


def test_bench_equals_the_cli(cli_bench):
    report = contact_rrt.bench(PENDULUM, trials=3)
    assert set(report) == set(cli_bench)
    assert [t["method"] for t in report["trials"]] == ["underactuated"] * 3 + ["baseline"] * 3
    assert [t["seed"] for t in report["trials"]] == [0, 1, 2] * 2
    assert bench_untimed(report) == bench_untimed(cli_bench)


def test_bench_options_are_the_clis():
    r = cli("bench", PENDULUM, "--trials", "2", "--seed", "5", "--method", "baseline", "--json")
    assert r.returncode == 0, r.stderr
    report = contact_rrt.bench([PENDULUM], trials=2, seed=5, method="baseline", threads=1)
    assert report["threads"] == 1
    assert bench_untimed(report) == bench_untimed(json.loads(r.stdout))
    with pytest.raises(contact_rrt.SceneError) as e:
        contact_rrt.bench(PENDULUM, trials=0)
    bad = cli("bench", PENDULUM, "--trials", "0")
    assert bad.returncode == 2
    assert python_terms(bad.stderr.strip().removesuffix(" (see --help)")) == "error: " + str(
        e.value
    )
    assert "'trials'" in str(e.value)
    with pytest.raises(TypeError, match="unexpected keyword argument 'trails'"):
        contact_rrt.bench(PENDULUM, trails=3)


def test_bench_report_from_trial_records(cli_bench):
    scene = contact_rrt.Scene(PENDULUM)
    records = [
        scene.bench_trial(method=m, seed=s, threads=1)
        for s in (2, 1, 0)
        for m in ("baseline", "underactuated")
    ]
    report = contact_rrt.bench_report(PENDULUM, records, methods=["underactuated", "baseline"])
    assert report["threads"] == 1
    assert bench_untimed(report) == bench_untimed(cli_bench)


def test_robustness_equals_the_cli():
    r = cli("robustness", PENDULUM, "--seeds", "2", "--json")
    assert r.returncode == 0, r.stderr
    expected = json.loads(r.stdout)
    reports = contact_rrt.robustness(PENDULUM, seeds=2)
    assert [m["mode"] for m in reports] == ["nominal", "robust 4"]
    assert robustness_untimed(reports) == robustness_untimed(expected)
    # One seed at a time, merged back by the library's code.
    scene = contact_rrt.Scene(PENDULUM)
    parts = [scene.robustness_seed(seed=s, threads=1) for s in (1, 0)]
    merged = [contact_rrt.robustness_report(PENDULUM, [p[mode] for p in parts]) for mode in (0, 1)]
    assert robustness_untimed(merged) == robustness_untimed(expected)


def test_sweep_without_ray_says_to_install_it(monkeypatch):
    monkeypatch.setitem(sys.modules, "ray", None)  # `import ray` raises ImportError
    with pytest.raises(ImportError, match="pip install ray"):
        contact_rrt.sweep(PENDULUM, 1)


def test_bench_runs_the_peers_as_the_cli_does():
    """The peers of Table I by group name, each row a method, with the plan from Python
    equal to the CLI's."""
    report = contact_rrt.bench(PENDULUM, trials=1, method="kinodynamic,cem-pinned", threads=2)
    assert [s["method"] for s in report["summary"]] == ["kino_rrt", "sst", "cem_pinned"]
    assert all(t["steps"] > 0 for t in report["trials"])
    scene = contact_rrt.Scene(PENDULUM)
    p = scene.plan(seed=0, method="kino-rrt", threads=1)
    r = cli("plan", PENDULUM, "--method", "kino-rrt", "--json", "--threads", "2")
    assert r.returncode == 0, r.stderr
    expected = json.loads(r.stdout)
    assert p.success == expected["success"]
    assert p.report["waypoints"] == expected["waypoints"]
    assert contact_rrt.method_names("kinodynamic") == ["kino-rrt", "sst"]
    assert len(contact_rrt.method_names("all")) == 9
    with pytest.raises(ValueError, match="unknown method"):
        contact_rrt.method_names("mcp")
