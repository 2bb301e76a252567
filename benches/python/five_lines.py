"""Plans the pendulum and the UR5 from Python, prints the tip errors, and replays the
pendulum plan in PyPI mujoco (run from the repository root, in the venv that
scripts/test-python.sh makes)."""
import contact_rrt, mujoco, numpy as np
p, u = contact_rrt.Scene("models/pendulum_shelf.xml").plan(seed=0), contact_rrt.Scene("models/ur5_paper_shelf.xml").plan(seed=0)
print("pendulum tip error", p.tip_error_m, "UR5 tip error", u.tip_error_m)
m = mujoco.MjModel.from_xml_path("models/pendulum_shelf.xml"); d = mujoco.MjData(m); d.qpos[:] = p.report["initial_qpos"]
for c in p.ctrl: d.ctrl[:] = c; mujoco.mj_step(m, d)
mujoco.mj_kinematics(m, d); print("replayed in mujoco", mujoco.__version__, "tip", d.site("tip").xpos[[0, 2]], "goal", p.report["goal_tip"])
