"""contact-rrt: sampling-based planning for underactuated and deformable systems that use
contact (Ma, Ratner, Lee, Tomlin), on the system MuJoCo 2.2.

>>> import contact_rrt
>>> scene = contact_rrt.Scene("models/pendulum_shelf.xml")
>>> plan = scene.plan(seed=0)
>>> plan.success, plan.tip_error_m, plan.ctrl.shape

`Scene(path, **overrides)` takes the CLI's scene overrides (goal, goal_base, tolerance,
max_dwell, uncertainty); `Scene.plan(**options)` the CLI's planning flags (seed, threads,
robust, time_limit, ...), and releases the GIL while it plans. A `Plan` has the report's
fields as attributes, `report` (a dict equal to plan.json), the numpy arrays `t`, `ctrl`,
`tip` and `x_a`, and `save(dir)`, which writes the set `plan --out DIR` writes. Bad input
raises `SceneError` (a `ValueError`) with the CLI's message; no plan raises `NoPlan`
carrying the reason, the report and the plan.

`Scene.executor(**options)` closes the loop in your own loop: it plans, then
`ex.step(t, qpos, qvel)` takes each observation of your world (a PyPI `mujoco` model, a
robot driver) and returns the ctrl to apply, replanning from the observed state on a
corrected model when the world leaves the plan's prediction; `ex.command(t)` gives the
ctrl between observations (docs/closed-loop.md).

`bench(scenes, **flags)` and `robustness(scenes, **flags)` run the CLI's jobs and return
their reports (dicts equal to bench.json / robustness.json); `sweep(scenes, seeds, ...)`
runs the same on a Ray cluster, one task per (scene, seed, method), and returns the same
report (`pip install ray`).

The extension links the system libmujoco 2.2 (libmujoco-dev) and keeps its symbols to
itself, so it can be imported in the same process as the `mujoco` package from PyPI,
which bundles its own libmujoco.
"""

import numpy as _numpy  # noqa: F401  (imported here, not inside the first plan() call)

from ._contact_rrt import (
    MUJOCO_VERSION,
    Executor,
    NoPlan,
    Plan,
    Scene,
    SceneError,
    __version__,
    bench,
    bench_report,
    method_names,
    robustness,
    robustness_report,
    scene_paths,
)
from .sweep import sweep

__all__ = [
    "Scene",
    "Plan",
    "Executor",
    "SceneError",
    "NoPlan",
    "bench",
    "robustness",
    "bench_report",
    "robustness_report",
    "scene_paths",
    "method_names",
    "sweep",
    "MUJOCO_VERSION",
    "__version__",
]
