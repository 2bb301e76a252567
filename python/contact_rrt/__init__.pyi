"""Type stubs of contact_rrt (the extension module contact_rrt._contact_rrt)."""

import os
from typing import Any, Dict, List, Literal, Optional, Sequence, Union

import numpy as np
import numpy.typing as npt

__version__: str
MUJOCO_VERSION: str
"""The version of the system libmujoco the extension links ("2.2.2")."""

_Path = Union[str, "os.PathLike[str]"]
_PointLike = Sequence[float]

class SceneError(ValueError):
    """Bad input: `str(e)` is the CLI's one-line message without its leading `error: `."""

class NoPlan(Exception):
    """No verified plan within the limits."""

    reason: str
    """Why: the CLI's `no plan: ` line, without that prefix."""
    report: Dict[str, Any]
    """The report, a dict equal to plan.json."""
    plan: "Plan"
    """The unverified plan (it can be saved like any other)."""

class Executor:
    """The closed loop (`Scene.executor`): observations in, ctrl out. Time t is the
    world's, s, 0 with the world at the scene's start (`plan.report["initial_qpos"]`, at
    rest)."""

    def step(self, t: float, qpos: Sequence[float], qvel: Sequence[float]) -> "npt.NDArray[np.float64]":
        """Takes the observation at `t` (the model's nq and nv) and returns the ctrl to
        apply now; may replan (the GIL released, Ctrl-C stops it). Raises `SceneError`
        on an observation that does not fit the model."""
    def command(self, t: float) -> "npt.NDArray[np.float64]":
        """The ctrl for the physics step that starts at `t`, up to the next observation."""
    @property
    def replans(self) -> List[dict]:
        """The replans so far: time, reason, latency, model correction, ..."""
    @property
    def kept(self) -> List[dict]:
        """The model corrections that kept the plan (its forecast landed)."""
    @property
    def done(self) -> bool:
        """True once the plan in force has ended and the world rests where it predicts."""
    @property
    def estimate(self) -> dict:
        """The model correction in force (factors and obstacle shifts)."""
    @property
    def plan(self) -> "Plan":
        """The first plan, made on the scene from its start."""
    @property
    def end_s(self) -> float:
        """When the newest plan's rows end, s of world time."""

class Scene:
    """A loaded scene: one MJCF file and its planning problem, overrides applied."""

    def __init__(
        self,
        path: _Path,
        *,
        goal: Optional[_PointLike] = None,
        goal_base: Optional[_PointLike] = None,
        tolerance: Optional[float] = None,
        max_dwell: Optional[float] = None,
        uncertainty: Optional[str] = None,
    ) -> None:
        """Loads `path` (the GIL released). The keywords are the CLI's `--goal`,
        `--goal-base`, `--tolerance`, `--max-dwell` and `--uncertainty`. Raises
        `SceneError` on bad input."""
    @property
    def path(self) -> str:
        """The scene file, as given."""
    @property
    def dim(self) -> Literal[2, 3]:
        """The dimension D of X_a: 2 (x, z) or 3 (x, y, z)."""
    @property
    def actuator_names(self) -> List[str]:
        """The actuator names: the columns of `Plan.ctrl`."""
    def plan(
        self,
        *,
        seed: int = 0,
        threads: Optional[int] = None,
        robust: int = 0,
        time_limit: float = 60.0,
        method: _Method = "underactuated",
        max_verifications: int = 8,
        max_rollouts: Optional[int] = None,
        robust_pass: float = 0.75,
        arrival_tolerance: Optional[float] = None,
        full_batches: bool = False,
        full_settles: bool = False,
        no_ahead: bool = False,
        drawn_order: bool = False,
        no_polish: bool = False,
        qpos: Optional[Sequence[float]] = None,
        qvel: Optional[Sequence[float]] = None,
    ) -> "Plan":
        """Plans (the GIL released) and verifies the plan by simulating it whole; the
        keywords are the CLI's `plan` flags (`time_limit` counts planning only: the scene
        is loaded). `qpos` and `qvel` (the model's nq and nv; qvel zeros if left out)
        plan from that measured state, as the CLI's `--start`: the part may be moving, X_a
        anywhere in the bounds. Returns a verified plan; raises `NoPlan` without one and `SceneError`
        on bad input. Ctrl-C stops it within a clock check (milliseconds) and raises
        `KeyboardInterrupt`, as do `bench`, `robustness` and their per-seed calls."""
    def executor(
        self,
        *,
        rate_hz: float = 50.0,
        latency_s: Optional[float] = None,
        noise_sigma: float = 0.0,
        deviation_m: Optional[float] = None,
        max_replans: int = 8,
        **plan_options: Any,
    ) -> Executor:
        """Plans (as `plan`, from the scene's start; raises `NoPlan` without a plan) and
        returns the closed loop's executor. `latency_s` is charged per replan (default:
        its measured time); `deviation_m` sets off a replan (default half the
        tolerance)."""
    def bench_trial(
        self,
        *,
        seed: int = 0,
        method: _Method = "underactuated",
        threads: Optional[int] = None,
        robust: int = 0,
        time_limit: float = 60.0,
        **options: Any,
    ) -> Dict[str, Any]:
        """One trial of `bench` (the GIL released): its record, a dict equal to an entry of
        bench.json's `trials`. Keywords: those of `plan`."""
    def robustness_seed(
        self,
        *,
        seed: int = 0,
        robust: int = 0,
        threads: Optional[int] = None,
        time_limit: float = 60.0,
        closed_loop: bool = False,
        latency: Optional[float] = None,
        **options: Any,
    ) -> List[Dict[str, Any]]:
        """One seed of `robustness` (the GIL released): the reports (nominal, robust K;
        `robust=0`: 4 members) of that seed alone; with `closed_loop=True` also in closed
        loop in each cell (`latency` s per replan, else measured). Keywords: those of `plan`
        but `method`."""

_Scenes = Union[_Path, Sequence[_Path]]
_Method = Literal[
    "underactuated",
    "underactuated-rest",
    "baseline",
    "predictive-sampling",
    "cem",
    "mppi",
    "cem-pinned",
    "kino-rrt",
    "sst",
]

def bench(
    scenes: _Scenes,
    *,
    trials: int = 20,
    seed: int = 0,
    method: Union[_Method, Literal["both", "paper", "mpc", "kinodynamic", "peers", "all"], str] = "both",
    threads: Optional[int] = None,
    robust: int = 0,
    time_limit: float = 60.0,
    **options: Any,
) -> Union[Dict[str, Any], List[Dict[str, Any]]]:
    """The CLI's `bench` (the GIL released): a dict equal to its bench.json for one scene
    file, else the suite's list. Keywords: `bench`'s flags and the scene overrides."""

def robustness(
    scenes: _Scenes,
    *,
    seeds: int = 20,
    seed: int = 0,
    robust: int = 0,
    threads: Optional[int] = None,
    time_limit: float = 60.0,
    closed_loop: bool = False,
    latency: Optional[float] = None,
    **options: Any,
) -> List[Dict[str, Any]]:
    """The CLI's `robustness` (the GIL released): a list equal to its robustness.json (per
    scene, nominal then robust). Keywords: its flags and the scene overrides;
    `closed_loop=True` runs each plan in closed loop in each held-out world too."""

def bench_report(
    scene: str,
    trials: Sequence[Dict[str, Any]],
    methods: Optional[Sequence[str]] = None,
    threads: int = 1,
) -> Dict[str, Any]:
    """One scene's bench report from its trial records (sorted by method, then seed), the
    summaries computed by the CLI's code."""

def robustness_report(scene: str, parts: Sequence[Dict[str, Any]]) -> Dict[str, Any]:
    """One scene and mode's robustness report from reports of that mode over some seeds,
    their plans joined in seed order, the tallies recomputed by the CLI's code."""

def scene_paths(scenes: _Scenes) -> List[str]:
    """The scene files of `scenes` (directories as their sorted *.xml files)."""

def sweep(
    scenes: _Scenes,
    seeds: Union[int, Sequence[int]] = 20,
    *,
    methods: Union[str, Sequence[str]] = "both",
    robust: int = 0,
    cells: bool = False,
    closed_loop: bool = False,
    latency: Optional[float] = None,
    seed: int = 0,
    address: Optional[str] = None,
    **options: Any,
) -> Union[Dict[str, Any], List[Dict[str, Any]]]:
    """`bench` (or with `cells=True`, `robustness`) on Ray, one task per (scene, seed,
    method); returns the report `bench` / `robustness` give for the same seeds."""

class Plan:
    """A plan: the report's fields as attributes, the rows as numpy arrays."""

    @property
    def report(self) -> Dict[str, Any]:
        """A new dict equal to plan.json."""
    @property
    def json(self) -> str:
        """plan.json's text, exactly as `plan --out` writes it."""
    @property
    def t(self) -> npt.NDArray[np.float64]:
        """Simulated time after each step of the verifying simulation, s (N)."""
    @property
    def ctrl(self) -> npt.NDArray[np.float64]:
        """ctrl applied before each step (N x nu)."""
    @property
    def tip(self) -> npt.NDArray[np.float64]:
        """The tip after each step (N x D)."""
    @property
    def x_a(self) -> npt.NDArray[np.float64]:
        """X_a after each step (N x D)."""
    @property
    def qpos(self) -> npt.NDArray[np.float64]:
        """qpos after each step (N x nq): the plan replayed in the scene's MuJoCo 2.2 on first
        use, the verifying simulation's states bit for bit."""
    @property
    def qvel(self) -> npt.NDArray[np.float64]:
        """qvel after each step (N x nv), replayed with `qpos`."""
    def save(self, dir: _Path, force: bool = False) -> None:
        """Writes the set `plan --out DIR` writes (plan.json, trajectory.csv, plan.svg,
        manifest.json), atomically. Raises `OSError` with the CLI's message if it may not
        (another command's set, foreign files: `force=True` replaces them)."""
    # The report's fields (docs/outputs.md), read from `report`:
    scene: str
    method: str
    seed: int
    success: bool
    failure: Optional[str]
    goal_tip: List[float]
    actuated_goal: List[float]
    tolerance_m: float
    final_tip: Optional[List[float]]
    tip_error_m: Optional[float]
    final_base: Optional[List[float]]
    base_error_m: Optional[float]
    final_status: Any
    pseudo_goal: Optional[List[float]]
    via_points: List[List[float]]
    transfer_speed_mps: Optional[float]
    escape_point: Optional[List[float]]
    max_robot_contact_force_n: float
    max_dwell_s: float
    waypoints: List[List[float]]
    rollouts: int
    rollouts_robot_contact: int
    accept_margin_m: float
    rollout_steps: int
    batches: int
    verifications: int
    rrt_iterations: int
    rrt_nodes: int
    sim_steps: int
    # actuators (name, force_limits, peak_force, peak_force_ratio, steps_at_limit,
    # first_at_limit_s), max_path_deviation_m / _at_s / _x_a, peak_speed_mps,
    # contact_peak_speed_mps: docs/outputs.md.
    flown: Dict[str, Any]
    timings: Dict[str, float]
    mujoco_version: str
    timestep_s: float
    initial_qpos: List[float]
    actuator_names: List[str]
    tip_site: str  # a site tip only
    tip_frame: Dict[str, Any]  # a body or geom tip only: kind, name, offset or end, local_point
    reach_m: float
    obstacles: List[Dict[str, str]]
    robust: Dict[str, Any]
    def __getattr__(self, name: str) -> Any: ...


def method_names(spec: str) -> List[str]:
    """The methods a `--method` value stands for (a method, a group: "both", "mpc",
    "kinodynamic", "peers", "all", or a comma list), by their CLI names."""
    ...
