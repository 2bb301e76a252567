"""The scenes in today's MuJoCo (the `mujoco` wheel from PyPI; the planner links 2.2.2).

- Every scene of models/ and tests/scenes/ (tests/scenes/refused/ aside: those are refused by
  contact-rrt's own checks, not by MuJoCo) loads.
- A verified plan of each default scene, replayed open loop as docs/outputs.md says
  (mj_resetData, qpos = initial_qpos, per row ctrl = the actuator columns, mj_step), lands its
  tip within the plan's tolerance of the goal tip. The plans come from the release binary
  (CONTACT_RRT_BIN, default target/release/contact-rrt), seed 0. MuJoCo 3 / 4 physics differ
  slightly from 2.2's, so the final tip is not bit for bit the plan's; how far it is from the
  plan's own final tip is printed (pytest -s) and bounded by the same tolerance.

Needs only mujoco, numpy and pytest (not the contact_rrt package).
"""
import csv
import json
import os
import pathlib
import subprocess

import mujoco
import numpy as np
import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]
BIN = pathlib.Path(os.environ.get("CONTACT_RRT_BIN", "target/release/contact-rrt"))
if not BIN.is_absolute():
    BIN = ROOT / BIN

DEFAULT_SCENES = [
    "models/pendulum_shelf.xml",
    "models/ur5_paper_shelf.xml",
    "models/gantry_pendulum_3d.xml",
    "models/ur5_paper_shelf_3d.xml",
]

# Default scenes whose replay in today's MuJoCo is known to miss the tolerance, with the
# measured numbers (none so far).
KNOWN_MISSES = {}


def scene_files():
    files = []
    for top in ("models", "tests/scenes"):
        for path in sorted((ROOT / top).rglob("*.xml")):
            rel = path.relative_to(ROOT)
            if rel.parts[:3] != ("tests", "scenes", "refused"):
                files.append(str(rel))
    return files


# Scenes written for MuJoCo 2.x only, with the reason: tests/scenes/mujoco22/ holds MuJoCo
# 2.2 composites that MuJoCo 3.0 removed (the rope composite, replaced by the cable).
MUJOCO22_ONLY = ("tests", "scenes", "mujoco22")


@pytest.mark.parametrize("scene", scene_files())
def test_the_scene_loads_in_todays_mujoco(scene):
    if pathlib.Path(scene).parts[:3] == MUJOCO22_ONLY:
        pytest.skip("a MuJoCo 2.2 composite (type=\"rope\") that MuJoCo 3.0 removed")
    model = mujoco.MjModel.from_xml_path(str(ROOT / scene))
    assert model.nu > 0


def replay(scene, out):
    """Final tip (3-vector) of the plan in `out` replayed on `scene` in today's MuJoCo."""
    plan = json.loads((out / "plan.json").read_text())
    model = mujoco.MjModel.from_xml_path(str(ROOT / scene))
    data = mujoco.MjData(model)
    mujoco.mj_resetData(model, data)
    data.qpos[:] = plan["initial_qpos"]
    ids = [mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_ACTUATOR, n) for n in plan["actuator_names"]]
    assert min(ids) >= 0, plan["actuator_names"]
    with open(out / "trajectory.csv", newline="") as f:
        rows = csv.DictReader(f)
        for row in rows:
            data.ctrl[ids] = [float(row[n]) for n in plan["actuator_names"]]
            mujoco.mj_step(model, data)
    mujoco.mj_kinematics(model, data)
    return plan, data.site(plan["tip_site"]).xpos.copy()


@pytest.mark.parametrize("scene", [s for s in DEFAULT_SCENES if (ROOT / s).exists()])
def test_a_verified_plan_lands_when_replayed_in_todays_mujoco(scene, tmp_path):
    if scene in KNOWN_MISSES:
        pytest.xfail(KNOWN_MISSES[scene])
    if not BIN.exists():
        pytest.skip(f"no contact-rrt binary at {BIN} (cargo build --release, or set CONTACT_RRT_BIN)")
    out = tmp_path / "plan"
    run = subprocess.run([str(BIN), "plan", scene, "--seed", "0", "--out", str(out)],
                         cwd=ROOT, capture_output=True, text=True, timeout=600)
    assert run.returncode == 0, run.stdout + run.stderr
    plan, tip = replay(scene, out)
    assert plan["success"]
    # A 2-D plan's points are (x, z); a 3-D plan's (x, y, z).
    axes = [0, 2] if len(plan["goal_tip"]) == 2 else [0, 1, 2]
    tip = tip[axes]
    to_goal = float(np.linalg.norm(tip - plan["goal_tip"]))
    to_plan = float(np.linalg.norm(tip - plan["final_tip"]))
    print(f"\n{scene}: MuJoCo {mujoco.__version__} final tip {np.round(tip, 5).tolist()}, "
          f"{to_goal * 1e3:.2f} mm from the goal tip (tolerance {plan['tolerance_m'] * 1e3:g} mm; "
          f"2.2.2's plan: {plan['tip_error_m'] * 1e3:.2f} mm), {to_plan:.1e} m from the "
          f"plan's own final tip")
    assert to_goal <= plan["tolerance_m"], (scene, to_goal, to_plan)
