"""Plans from any state in Python (issue 35, item 1): `Scene.plan(qpos=..., qvel=...)`
plans as the CLI's `--start` does, the part moving, and refuses a bad state with the
CLI's message as a SceneError. The CLI half is tests/suite/start_state.rs."""

import json
import subprocess

import numpy as np
import pytest

import contact_rrt
from test_package import PENDULUM, cli_bin, without_timings


def test_a_plan_from_a_measured_state_is_the_clis(tmp_path):
    scene = contact_rrt.Scene(PENDULUM)
    qpos, qvel = np.array([-0.5, 0.75, 0.4]), [0.0, 0.0, 2.0]
    p = scene.plan(seed=1, threads=2, qpos=qpos, qvel=qvel)
    assert p.success
    assert p.report["measured_start"] is True
    assert p.report["initial_qpos"] == list(qpos)
    assert p.report["initial_qvel"] == qvel
    start = tmp_path / "start.json"
    start.write_text(json.dumps({"qpos": list(qpos), "qvel": qvel}))
    r = subprocess.run(
        [cli_bin(), "plan", PENDULUM, "--seed", "1", "--threads", "2", "--json",
         "--start", str(start)],
        capture_output=True, text=True,
    )
    assert r.returncode == 0, r.stderr
    assert without_timings(json.loads(r.stdout)) == without_timings(p.report)
    # The scene itself still starts at rest at crrt_start.
    rest = scene.plan(seed=1, threads=2)
    assert rest.report["measured_start"] is False
    assert rest.report["initial_qvel"] == [0.0, 0.0, 0.0]


def test_qvel_defaults_to_zeros():
    p = contact_rrt.Scene(PENDULUM).plan(threads=2, qpos=[-0.5, 0.75, 0.0])
    assert p.report["initial_qvel"] == [0.0, 0.0, 0.0]


@pytest.mark.parametrize(
    "kw, message",
    [
        ({"qpos": [0.5, 1.3]}, "qpos has 2 values; the model's nq is 3"),
        ({"qpos": [0.5, 1.3, float("nan")]}, "qpos[2] is NaN"),
        ({"qpos": [-0.5, 0.75, 0.0], "qvel": [0, 0, float("inf")]}, "qvel[2] is inf"),
        ({"qpos": [9.5, 1.3, 0.0]}, "outside its range"),
        ({"qpos": [0.6, 0.7, 0.0]}, "the robot touches an obstacle"),
        ({"qvel": [0, 0, 0]}, "qvel is given without qpos"),
        ({"qpos": "0 0 0"}, "qpos must be a sequence of numbers, not a str"),
        ({"qpos": [0.5, "a", 0.0]}, "qpos must be a sequence of numbers"),
    ],
)
def test_bad_states_raise_scene_error(kw, message):
    with pytest.raises(contact_rrt.SceneError) as e:
        contact_rrt.Scene(PENDULUM).plan(threads=2, **kw)
    assert message in str(e.value), e.value
