"""`sweep`: the trials of `bench` (or the seeds of `robustness`) as Ray tasks, one per
(scene, seed, method), merged back into the report `bench(...)` / `robustness(...)` give
for the same seeds, by the library's own report code (`bench_report`,
`robustness_report`).

Ray is imported only when `sweep` runs (`pip install ray`). Each task plans with one
rollout thread (`num_cpus=1`; plans do not depend on the threads) on a scene its worker
process loaded once: a worker keeps the scenes it loaded for the tasks after.
"""

import json
import math
import os

from ._contact_rrt import (
    Scene,
    bench_report,
    check_run,
    method_names,
    robustness_report,
    scene_paths,
)

__all__ = ["sweep"]

# The scene overrides (the keywords of `Scene(...)`); every other option is a planning one.
_SCENE_KEYS = ("goal", "goal_base", "tolerance", "max_dwell", "uncertainty")

# This worker's scenes, by (path, overrides), and how many times each was loaded.
_SCENES = {}
_LOADS = {}

# The last sweep's tasks and, per worker process and scene file, the loads it did.
last_stats = {}


def _scene(path, overrides):
    key = (path, json.dumps(overrides, sort_keys=True))
    scene = _SCENES.get(key)
    if scene is None:
        scene = _SCENES[key] = Scene(path, **overrides)
        _LOADS[key] = _LOADS.get(key, 0) + 1
    return scene, _LOADS[key]


def _bench_task(path, overrides, method, seed, options):
    scene, loads = _scene(path, overrides)
    record = scene.bench_trial(method=method, seed=seed, threads=1, **options)
    return record, os.getpid(), loads


def _robustness_task(path, overrides, seed, options):
    scene, loads = _scene(path, overrides)
    modes = scene.robustness_seed(seed=seed, threads=1, **options)
    return modes, os.getpid(), loads


def _check_closed(cells, closed_loop, latency):
    """sweep()'s closed-loop keywords, checked before Ray starts, as the CLI checks
    `--closed-loop` and `--latency`."""
    if not isinstance(closed_loop, bool):
        raise TypeError(f"sweep(): closed_loop must be True or False, not {closed_loop!r}")
    if closed_loop and not cells:
        raise ValueError("sweep(closed_loop=True) runs the held-out grid: it needs cells=True")
    if latency is None:
        return
    if not closed_loop:
        raise ValueError("sweep(): latency needs closed_loop=True")
    if isinstance(latency, bool) or not isinstance(latency, (int, float)):
        raise TypeError(f"sweep(): latency must be a number of seconds, not {latency!r}")
    if not math.isfinite(latency) or latency < 0:
        raise ValueError(f"sweep(): latency must be a finite number >= 0, not {latency!r}")


def _import_ray():
    try:
        import ray
    except ImportError as e:
        raise ImportError(
            "contact_rrt.sweep needs Ray, which is not installed: pip install ray"
        ) from e
    return ray


def _methods(methods):
    """The methods a name, a group ("both", "mpc", "kinodynamic", "peers", "all") or a
    list of them stands for, as the CLI's --method reads them."""
    if methods is None:
        methods = "both"
    if isinstance(methods, str):
        return method_names(methods)
    return method_names(",".join(str(m) for m in methods))


def sweep(
    scenes,
    seeds=20,
    *,
    methods="both",
    robust=0,
    cells=False,
    closed_loop=False,
    latency=None,
    seed=0,
    address=None,
    **options,
):
    """Runs a bench (or, with `cells=True`, a robustness run) on Ray, one task per
    (scene, seed, method), and returns the report `bench(...)` (`robustness(...)`) gives
    for the same seeds: a dict for one scene file, else a list per scene (robustness: a
    list per scene and mode).

    `scenes`: a scene file, a directory of them, or a sequence. `seeds`: how many (from
    `seed`, like `--trials` / `--seeds`), or the seeds themselves. `methods`: "both",
    "underactuated", "baseline", a peer ("cem-pinned", ...), a group ("mpc",
    "kinodynamic", "peers", "all") or a list (bench only). `robust`: `--robust K` (for
    robustness, 0 means 4 members, as the CLI). `cells`: replay every verified plan on the
    held-out grid of cells (the robustness job) instead of the bench; with
    `closed_loop=True` (and `latency=S`, else measured), also in closed loop in each cell,
    as `robustness(closed_loop=True)`. `address`: the Ray
    cluster to join (`ray.init(address=...)`); without it, and with Ray not started yet,
    a local Ray is started (and shut down at the end). Other keywords: the options of
    `bench(...)` (scene overrides and planning flags, but `threads`: tasks use one).
    The report's `threads` is 1, the tasks'.
    """
    if "threads" in options:
        raise TypeError("sweep() plans with one thread per task: it takes no 'threads'")
    _check_closed(cells, closed_loop, latency)
    # Every argument checked as bench(...) checks it, before Ray starts.
    seed_list = check_run(scenes, seeds, seed=seed, robust=robust, **options)
    ray = _import_ray()
    overrides = {k: options.pop(k) for k in _SCENE_KEYS if k in options}
    plan_options = dict(options, robust=robust)
    if closed_loop:
        plan_options["closed_loop"] = True
        if latency is not None:
            plan_options["latency"] = latency
    method_list = _methods(methods)
    if cells and method_list != ["underactuated"] and methods not in (None, "both"):
        raise ValueError("sweep(cells=True) plans with the underactuated method only")
    files = scene_paths(scenes)
    started = not ray.is_initialized()
    if started:
        ray.init(address=address)
    try:
        if cells:
            task = ray.remote(num_cpus=1)(_robustness_task)
            jobs = [
                [task.remote(os.path.abspath(f), overrides, s, plan_options) for s in seed_list]
                for f in files
            ]
        else:
            task = ray.remote(num_cpus=1)(_bench_task)
            jobs = [
                [
                    task.remote(os.path.abspath(f), overrides, m, s, plan_options)
                    for m in method_list
                    for s in seed_list
                ]
                for f in files
            ]
        try:
            results = [ray.get(refs) for refs in jobs]
        except ray.exceptions.RayTaskError as e:
            # A task's SceneError or NoPlan as itself, the CLI's message, as bench() raises it.
            cause = getattr(e, "cause", None)
            if isinstance(cause, Exception):
                raise cause from None
            raise
    finally:
        if started:
            ray.shutdown()
    loads = {}
    for f, rs in zip(files, results):
        for _, pid, n in rs:
            loads.setdefault(pid, {})[f] = n
    last_stats.clear()
    last_stats.update(tasks=sum(len(rs) for rs in results), scene_loads=loads)
    if cells:
        reports = []
        for f, rs in zip(files, results):
            for mode in range(2):
                reports.append(robustness_report(f, [modes[mode] for modes, _, _ in rs]))
        return reports
    reports = [
        bench_report(f, [record for record, _, _ in rs], methods=method_list, threads=1)
        for f, rs in zip(files, results)
    ]
    return reports[0] if len(reports) == 1 else reports


# `contact_rrt.sweep` is this function (the package exports it under the module's name),
# so the last sweep's statistics hang on it as well: `contact_rrt.sweep.last_stats`.
sweep.last_stats = last_stats
