"""The 3-D scenes in today's MuJoCo (PyPI's `mujoco`, 3.x/4.x; the planner links 2.2.2),
seeds 0..N-1: each first plan replayed open loop in today's MuJoCo, then the same plan
executed in closed loop there through `Scene.executor()` (50 Hz, latency 50 ms), as
python/tests/test_executor.py does; the tip errors against the goal.

Usage: target/python-venv/bin/python benches/python/closed_loop_today.py [N]
"""
import sys
from pathlib import Path

import mujoco
import numpy as np

import contact_rrt

sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "python" / "tests"))
from test_executor import close_the_loop, error_to  # noqa: E402

N = int(sys.argv[1]) if len(sys.argv) > 1 else 10
ROOT = Path(__file__).resolve().parents[2]


def open_loop(plan, scene):
    model = mujoco.MjModel.from_xml_path(scene)
    data = mujoco.MjData(model)
    mujoco.mj_resetData(model, data)
    data.qpos[:] = plan.report["initial_qpos"]
    for u in plan.ctrl:
        data.ctrl[:] = u
        mujoco.mj_step(model, data)
    mujoco.mj_kinematics(model, data)
    return data.site(plan.report["tip_site"]).xpos.copy()


print(f"MuJoCo {mujoco.__version__}; planner {contact_rrt.MUJOCO_VERSION}")
for rel in ("models/gantry_pendulum_3d.xml", "models/ur5_paper_shelf_3d.xml"):
    scene = str(ROOT / rel)
    s = contact_rrt.Scene(scene)
    tol = None
    opened, closed, replans = [], [], 0
    for seed in range(N):
        ex = s.executor(seed=seed, threads=2, latency_s=0.05)
        tol = ex.plan.report["tolerance_m"]
        goal = ex.plan.report["goal_tip"]
        opened.append(error_to(open_loop(ex.plan, scene), goal))
        tip, _ = close_the_loop(ex, scene)
        closed.append(error_to(tip, goal))
        replans += len(ex.replans)
    print(
        f"{rel}: open loop {sum(e <= tol for e in opened)}/{N} within {tol * 1e3:.0f} mm "
        f"(worst {max(opened) * 1e3:.1f} mm), closed loop {sum(e <= tol for e in closed)}/{N} "
        f"(worst {max(closed) * 1e3:.1f} mm, {replans} replans)"
    )
