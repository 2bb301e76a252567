"""The closed loop in Python (issue 35, item 4): `Scene.executor()` closes the loop on a
world simulated in today's MuJoCo (PyPI's `mujoco`, not the 2.2.2 the planner links),
stepped by the test's own loop as a user's would be: observe at 50 Hz, `ex.step`, then
`ex.command` for every physics step in between."""

import mujoco
import numpy as np
import pytest

import contact_rrt
from test_package import PENDULUM, ROOT

GANTRY = str(ROOT / "models" / "gantry_pendulum_3d.xml")
UR5_3D = str(ROOT / "models" / "ur5_paper_shelf_3d.xml")
LOW4 = str(ROOT / "models" / "worlds" / "pendulum_shelf_low4.xml")


def close_the_loop(ex, world_file, rate_hz=50.0, settle_s=8.0):
    """Runs `ex` on `world_file` in today's MuJoCo from the plan's start; the final tip."""
    model = mujoco.MjModel.from_xml_path(world_file)
    data = mujoco.MjData(model)
    report = ex.plan.report
    mujoco.mj_resetData(model, data)
    data.qpos[:] = report["initial_qpos"]
    mujoco.mj_forward(model, data)
    every = max(1, round(1.0 / (rate_hz * model.opt.timestep)))
    k = 0
    while True:
        t = k * model.opt.timestep
        if k % every == 0:
            ex.step(t, data.qpos.copy(), data.qvel.copy())
            if ex.done:
                break
        if t > ex.end_s + settle_s:
            break
        data.ctrl[:] = ex.command(t)
        mujoco.mj_step(model, data)
        k += 1
    mujoco.mj_kinematics(model, data)
    return data.site(report["tip_site"]).xpos.copy(), report


def error_to(tip, goal):
    """Distance from a world tip (3-vector) to a plan's goal ((x, z) or (x, y, z))."""
    g = [goal[0], tip[1], goal[1]] if len(goal) == 2 else goal
    return float(np.linalg.norm(tip - np.array(g)))


def test_a_shelf_4_cm_lower_in_todays_mujoco_is_found_and_landed_on():
    ex = contact_rrt.Scene(PENDULUM).executor(seed=0, threads=2, latency_s=0.02)
    tip, report = close_the_loop(ex, LOW4)
    goal = [report["goal_tip"][0], report["goal_tip"][1] - 0.04]
    assert error_to(tip, goal) <= report["tolerance_m"]
    assert ex.replans, "the lower shelf should have set off a replan"
    assert abs(ex.estimate["obstacle_shift_m"][1] + 0.04) < 0.01


@pytest.mark.parametrize("scene,seed", [(GANTRY, 0), (GANTRY, 1), (UR5_3D, 0), (UR5_3D, 1)])
def test_the_3d_scenes_land_in_todays_mujoco_in_closed_loop(scene, seed):
    ex = contact_rrt.Scene(scene).executor(seed=seed, threads=2, latency_s=0.05)
    tip, report = close_the_loop(ex, scene)
    err = error_to(tip, report["goal_tip"])
    print(f"{scene} seed {seed}: {err * 1e3:.1f} mm, {len(ex.replans)} replans")
    assert err <= report["tolerance_m"]


def test_an_observation_that_does_not_fit_is_a_scene_error():
    ex = contact_rrt.Scene(PENDULUM).executor(threads=2)
    with pytest.raises(contact_rrt.SceneError, match="the model's nq is 3"):
        ex.step(0.0, [0.0, 1.0], [0.0, 0.0, 0.0])
    with pytest.raises(contact_rrt.SceneError, match="must be finite"):
        ex.step(0.0, [0.0, 1.0, float("nan")], [0.0, 0.0, 0.0])
    ctrl = ex.step(0.0, ex.plan.report["initial_qpos"], [0.0, 0.0, 0.0])
    assert ctrl.shape == (2,)
    assert np.array_equal(ctrl, ex.command(0.0))


@pytest.mark.parametrize("kw,message", [
    ({"rate_hz": 0}, "must be positive"),
    ({"rate_hz": float("nan")}, "not"),
    ({"noise_sigma": -1}, "must be 0 or more"),
    ({"latency_s": "soon"}, "not a number"),
])
def test_bad_executor_settings_are_scene_errors(kw, message):
    with pytest.raises(contact_rrt.SceneError, match=message):
        contact_rrt.Scene(PENDULUM).executor(**kw)


def test_robustness_runs_the_held_out_grid_in_closed_loop_too():
    [nominal, robust] = contact_rrt.robustness(
        PENDULUM, seeds=1, threads=2, closed_loop=True, latency=0.02
    )
    for r in (nominal, robust):
        assert r["closed_pairs_within"] == r["pairs"]
        assert r["closed_motion_ratio"] <= 1.2


def test_one_seed_at_a_time_in_closed_loop_merges_to_the_whole_run():
    """`Scene.robustness_seed(closed_loop=True)`, the task of `sweep(cells=True,
    closed_loop=True)`: one seed's reports carry the closed-loop columns, and the seeds
    merged by `robustness_report` equal the run over both."""
    whole = contact_rrt.robustness(PENDULUM, seeds=2, threads=2, closed_loop=True, latency=0.02)
    scene = contact_rrt.Scene(PENDULUM)
    parts = [
        scene.robustness_seed(seed=s, threads=1, closed_loop=True, latency=0.02) for s in (1, 0)
    ]
    for modes in parts:
        assert all(m["closed_pairs_within"] is not None for m in modes)
    merged = [contact_rrt.robustness_report(PENDULUM, [p[mode] for p in parts]) for mode in (0, 1)]
    for m, w in zip(merged, whole):
        for key in ("pairs", "pairs_within", "closed_pairs_within", "closed_motion_ratio"):
            assert m[key] == w[key], key
    # Without it, no closed-loop columns; a latency alone is refused as the CLI refuses it.
    assert "closed_pairs_within" not in scene.robustness_seed(seed=0, threads=1)[0]
    with pytest.raises(contact_rrt.SceneError, match="closed"):
        scene.robustness_seed(seed=0, latency=0.02)


@pytest.mark.parametrize(
    "kw, error",
    [
        (dict(closed_loop=True), ValueError),
        (dict(cells=True, closed_loop="yes"), TypeError),
        (dict(cells=True, latency=0.1), ValueError),
        (dict(cells=True, closed_loop=True, latency=-1.0), ValueError),
        (dict(cells=True, closed_loop=True, latency="soon"), TypeError),
    ],
)
def test_sweep_checks_its_closed_loop_keywords_before_ray(kw, error):
    with pytest.raises(error):
        contact_rrt.sweep(PENDULUM, 1, **kw)
