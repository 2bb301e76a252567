#!/usr/bin/env python3
"""A Python baseline of contact-rrt's RRT-underactuated planner, for same-run speed
comparisons (`benches/python/run.sh`).

The same algorithm as the Rust planner (src/planner.rs and the modules it calls), written
plainly on the `mujoco` package and OMPL from PyPI, in one process and one thread:

1. The scene: the MJCF file and its `<custom>` crrt_* metadata (README, "Scene metadata").
   The part is let go at the start until at rest (its rest posture); its reach from X_a
   gives the contact region C = X_a within the reach of an obstacle.
2. Pseudo goals p sampled in the band (reach, reach + 0.2 m] outside C, in batches of 8,
   refined by cross-entropy (src/pseudo_goal.rs: elite quarter, smoothing, floors, a
   quarter of each batch uniform; via points after 4 straight batches).
3. Each candidate rolled out in MuJoCo (src/rollout.rs): placed at p at rest, held until at
   rest (every |qvel| < 0.01 for 0.1 s, at most crrt_max_dwell), moved to g along a
   rest-to-rest trapezoidal time law at the candidate's speed and the scene's max accel,
   held at g until at rest (at most crrt_max_settle). Accepted when settled with tip and
   base within tolerance (the tip less a margin, 10% of the tolerance at first); a batch
   stops at its first accepted candidate. A robot geom touching an obstacle ends a rollout.
4. OMPL's RRT from the start to p avoiding C (edges checked exactly against the obstacle
   solids), shortcut by OMPL's PathSimplifier.
5. The whole plan simulated from the initial state (src/verify.rs): the path leg by leg at
   max speed and accel, the wait at p until at rest, the contact phase, the settle at g,
   every step recorded; success when tip and base end within tolerance.

Prints one JSON object (fields named as in `contact-rrt plan --json`). `timings.total_s`
is the planning time, scene loading excluded, as the Rust planner reports it.

Limits: direct actuation only (two slide position servos, e.g. models/pendulum_shelf.xml);
obstacles must be boxes aligned with the world axes; a start inside C is refused (the Rust
planner first moves out of C).
"""
import argparse
import importlib.metadata
import json
import math
import os
import sys
import time
import traceback

import mujoco
import numpy as np
try:
    from ompl import base as ob
    from ompl import geometric as og
    from ompl import util as ou

    ou.setLogLevel(ou.LOG_WARN)
    HAVE_OMPL = True
except ImportError:  # no OMPL wheel for this Python: the plain RRT below
    HAVE_OMPL = False
try:
    import scipy.spatial  # noqa: F401  (the plain RRT's k-d tree; imported before the clock starts)
except ImportError:
    pass
# numpy's random generators load on first use (~10 ms): part of importing, not of planning.
np.random.default_rng(0)

# Planner parameters: the Rust defaults (PlanConfig, SamplerParams, RrtParams, Rest).
BATCH_SIZE = 8
MAX_BATCHES = 40
BAND_M = 0.2
SPEED_RANGE = (0.1, 0.6)
ELITE_FRACTION = 0.25
STRAIGHT_BATCHES = 4
TRAIL_DRAWS = 4  # uniform draws of a slot that keeps the most trailing one
MAX_VIA = 2
RRT_STEP_M = 0.15
RRT_GOAL_BIAS = 0.15
SHORTCUT_ATTEMPTS = 60
INITIAL_MARGIN_FRACTION = 0.1
MAX_VERIFICATIONS = 8
REST_SPEED = 0.01
REST_HOLD_S = 0.1
CLOCK_EVERY = 32

SETTLED, STILL_MOVING, UNSTABLE, ROBOT_CONTACT, NOT_AT_REST, TIME_LIMIT = (
    "settled",
    "still_moving",
    "unstable",
    "robot_contact",
    "not_at_rest",
    "time_limit",
)
OTHER, OBSTACLE, ROBOT, PART = range(4)


class SceneError(Exception):
    pass


class Stop(Exception):
    """A simulation stopped before its end: status and why."""

    def __init__(self, status, why=""):
        super().__init__(why)
        self.status = status
        self.why = why


def dist(a, b):
    return math.hypot(a[0] - b[0], a[1] - b[1])


def lerp(a, b, t):
    return (a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1]))


# ---------------------------------------------------------------------------------------
# Geometry: axis-aligned boxes in the x-z plane of motion (the 3-D distance, with the
# plane's y offset from the box).


class Box:
    def __init__(self, name, center, half, plane_y):
        self.name = name
        self.lo = (center[0] - half[0], center[2] - half[2])
        self.hi = (center[0] + half[0], center[2] + half[2])
        self.ylo, self.yhi, self.plane_y = center[1] - half[1], center[1] + half[1], plane_y

    def _dy(self, oy):
        y = self.plane_y + oy
        return max(self.ylo - y, 0.0, y - self.yhi)

    def dist2d(self, p):
        dx = max(self.lo[0] - p[0], 0.0, p[0] - self.hi[0])
        dz = max(self.lo[1] - p[1], 0.0, p[1] - self.hi[1])
        return math.hypot(dx, dz)

    def distance(self, p, oy=0.0):
        return math.hypot(self.dist2d(p), self._dy(oy))

    def signed_distance(self, p):
        d = self.dist2d(p)
        if d > 0.0:
            return d
        return -min(p[0] - self.lo[0], self.hi[0] - p[0], p[1] - self.lo[1], self.hi[1] - p[1])

    def _crosses(self, a, b):
        # Liang-Barsky clip of segment ab against the rectangle.
        t0, t1 = 0.0, 1.0
        d = (b[0] - a[0], b[1] - a[1])
        for k in (0, 1):
            if abs(d[k]) < 1e-15:
                if a[k] < self.lo[k] or a[k] > self.hi[k]:
                    return False
                continue
            u = (self.lo[k] - a[k]) / d[k]
            v = (self.hi[k] - a[k]) / d[k]
            if u > v:
                u, v = v, u
            t0, t1 = max(t0, u), min(t1, v)
            if t0 > t1:
                return False
        return True

    def distance_segment(self, a, b, offset):
        """Exact distance from segment ab, shifted by the ball's offset, to the box."""
        a = (a[0] + offset[0], a[1] + offset[2])
        b = (b[0] + offset[0], b[1] + offset[2])
        if self._crosses(a, b):
            d2 = 0.0
        else:
            # Two disjoint convex sets: the closest pair has a vertex of one of them.
            d2 = min(self.dist2d(a), self.dist2d(b))
            for c in (self.lo, (self.lo[0], self.hi[1]), self.hi, (self.hi[0], self.lo[1])):
                d2 = min(d2, point_segment(c, a, b))
        return math.hypot(d2, self._dy(offset[1]))


def point_segment(p, a, b):
    ab = (b[0] - a[0], b[1] - a[1])
    n = ab[0] * ab[0] + ab[1] * ab[1]
    t = 0.0 if n == 0.0 else ((p[0] - a[0]) * ab[0] + (p[1] - a[1]) * ab[1]) / n
    t = min(max(t, 0.0), 1.0)
    return dist(p, (a[0] + t * ab[0], a[1] + t * ab[1]))


# ---------------------------------------------------------------------------------------
# Time law: rest-to-rest trapezoids leg by leg (src/schedule.rs).


class Schedule:
    def __init__(self, points, v_max, a_max):
        self.legs = []
        t = 0.0
        for a, b in zip(points, points[1:]):
            length = dist(a, b)
            if length == 0.0:
                continue
            v = min(v_max, math.sqrt(length * a_max))
            dur = v / a_max + length / v
            self.legs.append((a, b, length, v, a_max, t, dur))
            t += dur
        self.start, self.end, self.duration = points[0], points[-1], t
        self.ends = [leg[5] + leg[6] for leg in self.legs]

    def at(self, t):
        if t <= 0.0 or not self.legs:
            return self.start
        if t >= self.duration:
            return self.end
        i = 0
        while i < len(self.legs) - 1 and self.ends[i] <= t:
            i += 1
        a, b, length, v, acc, t0, dur = self.legs[i]
        t = min(max(t - t0, 0.0), dur)
        t_acc = v / acc
        if t < t_acc:
            s = 0.5 * acc * t * t
        elif t <= dur - t_acc:
            s = 0.5 * v * t_acc + v * (t - t_acc)
        else:
            r = dur - t
            s = length - 0.5 * acc * r * r
        return lerp(a, b, min(max(s / length, 0.0), 1.0))


# ---------------------------------------------------------------------------------------
# The scene (src/scene/mod.rs, src/actuation/direct.rs, src/region.rs).


def _custom_text(m, name):
    i = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_TEXT, name)
    if i < 0:
        return None
    adr, size = m.text_adr[i], m.text_size[i]
    return m.text_data[adr : adr + size].split(b"\0")[0].decode().split()


def _custom_numeric(m, name, default=None):
    i = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_NUMERIC, name)
    if i < 0:
        if default is None:
            raise SceneError(f"missing <numeric name=\"{name}\">")
        return default
    return [float(v) for v in m.numeric(name).data]


class Scene:
    def __init__(self, path, goal_tip=None, goal_base=None, tolerance=None):
        m = mujoco.MjModel.from_xml_path(path)
        self.model, self.path = m, path
        if _custom_text(m, "crrt_ik_site") is not None:
            raise SceneError(
                "IK actuation (crrt_ik_site, the UR5 scene) is not implemented in the Python baseline"
            )
        names = _custom_text(m, "crrt_actuators")
        tip = _custom_text(m, "crrt_tip_site")
        obstacles = _custom_text(m, "crrt_obstacles")
        if not names or len(names) != 2 or not tip or not obstacles:
            raise SceneError("crrt_actuators (2 names), crrt_tip_site and crrt_obstacles are required")
        b = _custom_numeric(m, "crrt_bounds")
        self.bounds = ((b[0], b[1]), (b[2], b[3]))
        self.start = tuple(_custom_numeric(m, "crrt_start"))
        self.goal_tip = tuple(goal_tip or _custom_numeric(m, "crrt_goal_tip"))
        self.goal_base = tuple(goal_base or _custom_numeric(m, "crrt_goal_base"))
        self.tol = tolerance or _custom_numeric(m, "crrt_tolerance")[0]
        self.max_speed = _custom_numeric(m, "crrt_max_speed", [0.8])[0]
        self.max_accel = _custom_numeric(m, "crrt_max_accel", [3.0])[0]
        self.max_dwell = _custom_numeric(m, "crrt_max_dwell", [20.0])[0]
        self.max_settle = _custom_numeric(m, "crrt_max_settle", [4.0])[0]
        self.dt = m.opt.timestep
        self.tip_site = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_SITE, tip[0])
        if self.tip_site < 0:
            raise SceneError(f"no site `{tip[0]}`")
        d = mujoco.MjData(m)
        self._axes(m, d, names)
        self.warnings = [
            mujoco.mjtWarning.mjWARN_BADQACC,
            mujoco.mjtWarning.mjWARN_BADQVEL,
            mujoco.mjtWarning.mjWARN_BADQPOS,
        ]

        # Roles of the geoms: obstacle, part (below the carrier, on joints of its own),
        # robot (moves otherwise), other static scenery.
        self.rest_posture = []
        self.place(d, self.start)
        self.plane_y = float(d.xpos[self.carrier][1])
        self.obstacles = []
        obstacle_ids = []
        for n in obstacles:
            g = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, n)
            if g < 0:
                raise SceneError(f"`crrt_obstacles` names geom `{n}`, which the model does not have")
            if m.geom_type[g] != mujoco.mjtGeom.mjGEOM_BOX:
                raise SceneError(f"obstacle `{n}`: the Python baseline handles boxes only")
            if np.abs(d.geom_xmat[g] - np.eye(3).ravel()).max() > 1e-9:
                raise SceneError(f"obstacle `{n}`: the Python baseline handles axis-aligned boxes only")
            self.obstacles.append(Box(n, d.geom_xpos[g].copy(), m.geom_size[g].copy(), self.plane_y))
            obstacle_ids.append(g)
        self.roles = []
        for g in range(m.ngeom):
            body = m.geom_bodyid[g]
            if g in obstacle_ids:
                self.roles.append(OBSTACLE)
            elif self.in_part(body):
                self.roles.append(PART)
            elif m.body_weldid[body] != 0:
                self.roles.append(ROBOT)
            else:
                self.roles.append(OTHER)
        static = np.array([r in (OBSTACLE, OTHER) for r in self.roles])
        robot = np.array([r == ROBOT for r in self.roles])
        # touch_pair[g1, g2]: a robot geom against anything static.
        self.touch_pair = np.outer(robot, static) | np.outer(static, robot)

        # The initial state: the part let go from the model's pose at the start, at rest.
        self.place(d, self.start)
        watch = RestWatch(self.dt)
        for _ in range(int(math.ceil(max(self.max_dwell, 5.0) / self.dt))):
            mujoco.mj_step(m, d)
            if watch.update(d.qvel):
                break
        else:
            raise SceneError("the part does not come to rest at the start")
        self.initial_qpos = d.qpos.copy()
        self.rest_posture = [(a, float(self.initial_qpos[a])) for a in range(m.nq) if a not in self.actuated_qpos]
        self.place(d, self.start)
        # Reach of the part from X_a, and the carrier's own geoms as balls around X_a.
        origin = d.xpos[self.carrier].copy()
        self.reach, self.carrier_balls = 0.0, []
        for g in range(m.ngeom):
            body = m.geom_bodyid[g]
            p = d.geom_xpos[g]
            if self.rigid_with_carrier(body):
                self.carrier_balls.append((tuple(p - origin), float(m.geom_rbound[g])))
            elif self.in_part(body):
                self.reach = max(self.reach, float(np.linalg.norm(p - origin) + m.geom_rbound[g]))
        if self.reach <= 0.0:
            raise SceneError("the carrier holds no underactuated part with geoms")
        if self.in_contact_region(self.start):
            raise SceneError("a start inside C (which needs a move out of C first) is not implemented")

    def _axes(self, m, d, names):
        joints = []
        for n in names:
            a = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_ACTUATOR, n)
            if a < 0:
                raise SceneError(f"no actuator `{n}`")
            j = m.actuator_trnid[a][0]
            if m.jnt_type[j] != mujoco.mjtJoint.mjJNT_SLIDE:
                raise SceneError(f"actuator `{n}` does not drive a slide joint")
            gain, bias = m.actuator_gainprm[a][0], m.actuator_biasprm[a][:2]
            if gain <= 0 or bias[1] >= 0:
                raise SceneError(f"actuator `{n}` is not a position servo")
            joints.append((a, j, gain, bias[0], bias[1], m.actuator_gear[a][0]))

        def depth(b):
            k = 0
            while b != 0:
                b, k = m.body_parentid[b], k + 1
            return k

        self.carrier = max((m.jnt_bodyid[j[1]] for j in joints), key=depth)
        mujoco.mj_resetData(m, d)
        for j in joints:
            d.qpos[m.jnt_qposadr[j[1]]] = 0.0
        mujoco.mj_kinematics(m, d)
        origin = d.xpos[self.carrier]
        self.axes = [None, None]
        for a, j, gain, b0, b1, gear in joints:
            ax = d.xaxis[j]
            k = 0 if abs(ax[1]) < 1e-9 and abs(ax[2]) < 1e-9 else 1
            if k == 1 and (abs(ax[0]) > 1e-9 or abs(ax[1]) > 1e-9):
                raise SceneError("slide axes must be world x and z")
            if self.axes[k] is not None:
                raise SceneError("two actuators on one axis")
            self.axes[k] = dict(
                act=a,
                qpos=m.jnt_qposadr[j],
                sign=math.copysign(1.0, ax[2 * k]),
                offset=float(origin[2 * k]),
                servo=(gain, b0, b1, gear),
            )
        self.actuated_qpos = [ax["qpos"] for ax in self.axes]
        self.servos = [
            (ax["act"], ax["qpos"], ax["sign"], ax["offset"],
             ax["servo"][1] == 0 and ax["servo"][2] == -ax["servo"][0] and ax["servo"][3] == 1, ax["servo"])
            for ax in self.axes
        ]

    def below_carrier(self, body):
        m = self.model
        while body != 0:
            body = m.body_parentid[body]
            if body == self.carrier:
                return True
        return False

    def rigid_with_carrier(self, body):
        m = self.model
        return body == self.carrier or (
            self.below_carrier(body) and m.body_weldid[body] == m.body_weldid[self.carrier]
        )

    def in_part(self, body):
        return self.below_carrier(body) and not self.rigid_with_carrier(body)

    # Actuation.
    def command(self, d, target):
        ctrl = d.ctrl
        for k, (act, _, sign, offset, identity, (gain, b0, b1, gear)) in enumerate(self.servos):
            q = (target[k] - offset) * sign
            ctrl[act] = q if identity else -(b0 + b1 * gear * q) / gain

    def measure(self, d):
        q = d.qpos
        (_, qx, sx, ox, _, _), (_, qz, sz, oz, _, _) = self.servos
        return (ox + sx * q[qx], oz + sz * q[qz])

    def place(self, d, at):
        """Reset, X_a at `at`, the part in its rest posture, at rest, servos holding."""
        m = self.model
        mujoco.mj_resetData(m, d)
        for adr, v in self.rest_posture:
            d.qpos[adr] = v
        for k, ax in enumerate(self.axes):
            d.qpos[ax["qpos"]] = (at[k] - ax["offset"]) * ax["sign"]
        self.command(d, at)
        mujoco.mj_forward(m, d)

    def start_initial(self, d):
        self.place(d, self.start)
        for a, v in enumerate(self.initial_qpos):
            if a not in self.actuated_qpos:
                d.qpos[a] = v
        mujoco.mj_forward(self.model, d)

    def tip(self, d):
        p = d.site_xpos[self.tip_site]
        return (float(p[0]), float(p[2]))

    # Region.
    def in_bounds(self, p):
        (x0, z0), (x1, z1) = self.bounds
        return x0 <= p[0] <= x1 and z0 <= p[1] <= z1

    def obstacle_distance(self, p):
        return min(o.distance(p) for o in self.obstacles)

    def in_contact_region(self, p):
        return self.obstacle_distance(p) <= self.reach

    def segment_free(self, a, b, contact_region):
        """Segment ab in bounds and its keep-out balls off every obstacle: the part's
        reach and the carrier's geoms (contact_region) or the carrier's geoms alone."""
        if not (self.in_bounds(a) and self.in_bounds(b)):
            return False
        balls = list(self.carrier_balls)
        if contact_region:
            balls.append(((0.0, 0.0, 0.0), self.reach))
        return all(o.distance_segment(a, b, off) > r for off, r in balls for o in self.obstacles)

    def path_free(self, pts, contact_region):
        return all(self.segment_free(a, b, contact_region) for a, b in zip(pts, pts[1:]))


# ---------------------------------------------------------------------------------------
# Simulation (src/rollout.rs, src/rest.rs, src/verify.rs).


class RestWatch:
    def __init__(self, dt):
        self.need = max(int(math.ceil(REST_HOLD_S / dt)), 1)
        self.calm = 0

    def update(self, qvel):
        self.calm = 0 if np.abs(qvel).max() > REST_SPEED else self.calm + 1
        return self.calm >= self.need


class Outcome:
    def __init__(self, status, tip=None, base=None, sc=None, steps=0, why=""):
        self.status, self.steps, self.why = status, steps, why
        self.tip, self.base = tip, base
        if tip is None:
            self.tip_error = self.base_error = math.inf
        else:
            self.tip_error = dist(tip, sc.goal_tip)
            self.base_error = dist(base, sc.goal_base)
        self.arrival = math.inf
        self.dwell_steps = 0

    def within(self, tip_tol, base_tol):
        return self.status == SETTLED and self.tip_error <= tip_tol and self.base_error <= base_tol


class Sim:
    def __init__(self, sc, d, deadline, record=False, stop_on_touch=True):
        self.sc, self.d, self.m = sc, d, sc.model
        self.deadline, self.steps = deadline, 0
        self.rows = [] if record else None
        self.stop_on_touch, self.touched = stop_on_touch, None
        self.warn = [d.warning[w] for w in sc.warnings]

    def step(self):
        if self.steps % CLOCK_EVERY == 0 and time.perf_counter() >= self.deadline:
            raise Stop(TIME_LIMIT, "time limit")
        m, d, sc = self.m, self.d, self.sc
        mujoco.mj_step(m, d)
        self.steps += 1
        w = self.warn
        if w[0].number or w[1].number or w[2].number:
            raise Stop(UNSTABLE, "MuJoCo reported a bad qpos, qvel or qacc")
        if d.ncon:
            # (The contacts' geom pairs as one array: iterating d.contact costs ~90 us.)
            c = d.contact
            if sc.touch_pair[c.geom1, c.geom2].any():
                self.touched = d.time
                if self.stop_on_touch:
                    raise Stop(ROBOT_CONTACT, "a robot geom touched an obstacle")
        if self.rows is not None:
            # After mj_step the poses belong to the state before integration.
            mujoco.mj_kinematics(m, d)
            self.rows.append((d.time, d.ctrl.copy(), sc.tip(d), sc.measure(d)))

    def follow(self, law):
        n = int(math.ceil(law.duration / self.sc.dt))
        for k in range(n):
            self.sc.command(self.d, law.at(k * self.sc.dt))
            self.step()

    def hold_until_rest(self, target, max_s):
        self.sc.command(self.d, target)
        watch = RestWatch(self.sc.dt)
        for _ in range(int(math.ceil(max_s / self.sc.dt))):
            self.step()
            if watch.update(self.d.qvel):
                return True
        return False

    def tip_error_now(self):
        mujoco.mj_kinematics(self.m, self.d)
        return dist(self.sc.tip(self.d), self.sc.goal_tip)

    def finish(self, settled=None, stop=None):
        sc, d = self.sc, self.d
        if stop is not None:
            o = Outcome(stop.status, steps=self.steps, why=stop.why)
        else:
            mujoco.mj_kinematics(self.m, d)
            o = Outcome(SETTLED if settled else STILL_MOVING, sc.tip(d), sc.measure(d), sc, self.steps)
        if self.touched is not None and o.status != ROBOT_CONTACT:
            o.status, o.why = ROBOT_CONTACT, "a robot geom touched an obstacle"
        return o


class Candidate:
    def __init__(self, p, via, g, speed):
        self.p, self.via, self.g, self.speed = p, via, g, speed

    def polyline(self):
        return [self.p, *self.via, self.g]


def rollout(sc, d, c, deadline):
    law = Schedule(c.polyline(), c.speed, sc.max_accel)
    sc.place(d, c.p)
    sim = Sim(sc, d, deadline)
    dwell, arrival = 0, math.inf
    try:
        sim.hold_until_rest(c.p, sc.max_dwell)
        dwell = sim.steps
        sim.follow(law)
        arrival = sim.tip_error_now()
        o = sim.finish(settled=sim.hold_until_rest(c.g, sc.max_settle))
    except Stop as s:
        o = sim.finish(stop=s)
    o.dwell_steps, o.arrival = dwell, arrival
    return o


def verify(sc, d, path, c, deadline):
    """The whole plan from the initial state, every step recorded."""
    sc.start_initial(d)
    sim = Sim(sc, d, deadline, record=True, stop_on_touch=False)
    try:
        sim.follow(Schedule(path, sc.max_speed, sc.max_accel))
        if not sim.hold_until_rest(c.p, sc.max_dwell):
            raise Stop(NOT_AT_REST, "the part was still moving after the longest dwell at p")
        sim.follow(Schedule(c.polyline(), c.speed, sc.max_accel))
        o = sim.finish(settled=sim.hold_until_rest(sc.goal_base, sc.max_settle))
    except Stop as s:
        o = sim.finish(stop=s)
    return o, sim.rows


# ---------------------------------------------------------------------------------------
# Pseudo-goal sampler with cross-entropy refinement (src/pseudo_goal.rs).


class Sampler:
    def __init__(self, sc, rng):
        self.sc, self.rng = sc, rng
        self.goal = sc.goal_base
        self.speed = (min(SPEED_RANGE[0], sc.max_speed), min(SPEED_RANGE[1], sc.max_speed))
        self.gaussians = [None, None, None]
        self.batches = 0
        # Where the part should lie, seen from the actuated goal (the trail order).
        t = (sc.goal_tip[0] - self.goal[0], sc.goal_tip[1] - self.goal[1])
        n = math.hypot(*t)
        self.trail = (t[0] / n, t[1] / n) if n > 1e-9 else None

    def trail_score(self, c):
        # Cosine between the part's goal direction and where the last leg comes from.
        if self.trail is None:
            return 0.0
        frm = c.via[-1] if c.via else c.p
        f = (frm[0] - self.goal[0], frm[1] - self.goal[1])
        n = math.hypot(*f)
        if n < 1e-12:
            return 0.0
        return (f[0] * self.trail[0] + f[1] * self.trail[1]) / n

    def admissible(self, p, via):
        sc = self.sc
        if not sc.in_bounds(p):
            return False
        d = sc.obstacle_distance(p)
        if not (sc.reach < d <= sc.reach + BAND_M):
            return False
        return sc.path_free([p, *via, self.goal], contact_region=False)

    def _point(self):
        (x0, z0), (x1, z1) = self.sc.bounds
        return (self.rng.uniform(x0, x1), self.rng.uniform(z0, z1))

    def uniform_via(self, p, n):
        via, frm = [], p
        for _ in range(n):
            w = self._point()
            via.append(w)
            if dist(w, self.goal) > dist(frm, self.goal):
                break
            frm = w
        return via

    def uniform(self, n_via):
        for _ in range(10_000):
            p = self._point()
            via = []
            if n_via > 0:
                via = self.uniform_via(p, n_via)
                if len(via) != n_via or dist(via[-1], self.goal) > dist(p, self.goal):
                    continue
            if self.admissible(p, via):
                return Candidate(p, via, self.goal, self.rng.uniform(*self.speed))
        return None

    def gaussian(self, g, n_via):
        mean, std = g
        for _ in range(200):
            x = mean + std * self.rng.standard_normal(len(mean))
            p = (float(x[0]), float(x[1]))
            via = [(float(x[3 + 2 * i]), float(x[4 + 2 * i])) for i in range(n_via)]
            if self.admissible(p, via):
                return Candidate(p, via, self.goal, float(np.clip(x[2], *self.speed)))
        return self.uniform(n_via)

    def via_count(self, i):
        if self.batches < STRAIGHT_BATCHES or MAX_VIA == 0:
            return 0
        return (0, 0, 1, min(MAX_VIA, 2))[i % 4]

    def next_batch(self):
        explore = BATCH_SIZE // 4
        drawn = []  # (candidate, drawn uniformly)
        for i in range(BATCH_SIZE):
            n_via = self.via_count(i)
            g = self.gaussians[n_via]
            if g is not None and (n_via > 0 or i >= explore) and not (n_via > 0 and self.rng.random() < 0.25):
                c, uniform = self.gaussian(g, n_via), False
            else:
                # Before anything is learned, every other slot keeps the most trailing of
                # TRAIL_DRAWS draws.
                tries = TRAIL_DRAWS if g is None and self.trail is not None and i % 2 == 1 else 1
                best = None
                for _ in range(tries):
                    u = self.uniform(n_via)
                    if u is not None and (best is None or self.trail_score(u) >= self.trail_score(best)):
                        best = u
                c, uniform = best, True
            if c is not None:
                drawn.append((c, uniform))
        # Refined draws first, then uniform ones, best trailing first (a stable sort).
        if self.trail is not None:
            drawn.sort(key=lambda cu: -self.trail_score(cu[0]) if cu[1] else -math.inf)
        self.batches += 1
        return [c for c, _ in drawn] or None

    def update(self, batch, outcomes, tol):
        def score(i):
            o = outcomes[i]
            return o.tip_error + o.base_error + (0.0 if o.status == SETTLED else tol)

        for n_via in range(3):
            order = [i for i in range(len(batch)) if len(batch[i].via) == n_via]
            if not order:
                continue
            order.sort(key=lambda i: (score(i), i))
            n = min(max(int(math.ceil(len(order) * ELITE_FRACTION)), 2), len(order))
            elite = [
                [batch[i].p[0], batch[i].p[1], batch[i].speed, *[v for w in batch[i].via for v in w]]
                for i in order[:n]
                if math.isfinite(score(i))
            ]
            if not elite:
                continue
            e = np.array(elite)
            mean, std = e.mean(axis=0), e.std(axis=0)
            old_m, old_s = self.gaussians[n_via] or (mean.copy(), np.full(len(mean), 0.15))
            floor = np.full(len(mean), 0.02)
            floor[2] = 0.03
            std = np.maximum(0.7 * std + 0.3 * old_s, floor)
            mean = 0.7 * mean + 0.3 * old_m
            self.gaussians[n_via] = (mean, std)


# ---------------------------------------------------------------------------------------
# RRT to the pseudo goal avoiding C: OMPL's RRT with an exact motion validator.


class Rrt:
    def __init__(self, sc):
        self.sc = sc
        space = ob.RealVectorStateSpace(2)
        bounds = ob.RealVectorBounds(2)
        (x0, z0), (x1, z1) = sc.bounds
        bounds.setLow(0, x0)
        bounds.setHigh(0, x1)
        bounds.setLow(1, z0)
        bounds.setHigh(1, z1)
        space.setBounds(bounds)
        si = ob.SpaceInformation(space)
        si.setStateValidityChecker(lambda s: sc.segment_free((s[0], s[1]), (s[0], s[1]), True))

        class Exact(ob.MotionValidator):
            def checkMotion(self, a, b):
                return sc.segment_free((a[0], a[1]), (b[0], b[1]), True)

        self.validator = Exact(si)
        si.setMotionValidator(self.validator)
        si.setup()
        self.si = si

    def plan(self, start, goal, deadline):
        si = self.si
        s, g = si.allocState(), si.allocState()
        s[0], s[1] = start
        g[0], g[1] = goal
        pdef = ob.ProblemDefinition(si)
        pdef.setStartAndGoalStates(s, g, 1e-9)
        rrt = og.RRT(si)
        rrt.setRange(RRT_STEP_M)
        rrt.setGoalBias(RRT_GOAL_BIAS)
        rrt.setProblemDefinition(pdef)
        rrt.setup()
        status = rrt.solve(max(deadline - time.perf_counter(), 1e-3))
        if str(status) != "Exact solution":
            return None, str(status)
        path = pdef.getSolutionPath()
        og.PathSimplifier(si).reduceVertices(path, SHORTCUT_ATTEMPTS, SHORTCUT_ATTEMPTS, 1.0)
        pts = [(path.getState(i)[0], path.getState(i)[1]) for i in range(path.getStateCount())]
        pts[0], pts[-1] = tuple(start), tuple(goal)
        return pts, ""


class PlainRrt:
    """The Rust RRT (src/rrt.rs) on numpy and scipy: goal bias, step length, nearest
    neighbours from a cKDTree (rebuilt every 32 nodes; newer nodes searched directly),
    20 000 iterations at most, 60 random shortcuts."""

    MAX_ITERATIONS = 20_000

    def __init__(self, sc, rng):
        from scipy.spatial import cKDTree  # imported at start-up (see the imports)

        self.sc, self.rng, self.kdtree = sc, rng, cKDTree

    def plan(self, start, goal, deadline):
        sc, rng = self.sc, self.rng
        free = lambda a, b: sc.segment_free(a, b, True)
        if not free(start, start) or not free(goal, goal):
            return None, "start or goal not free"
        nodes, parent = [tuple(start)], [0]
        last = None
        if free(start, goal):
            last = 0
        (x0, z0), (x1, z1) = sc.bounds
        tree, indexed = None, 0
        for it in range(1, self.MAX_ITERATIONS + 1):
            if last is not None:
                break
            if it % 64 == 0 and time.perf_counter() >= deadline:
                return None, "time limit"
            sample = goal if rng.random() < RRT_GOAL_BIAS else (rng.uniform(x0, x1), rng.uniform(z0, z1))
            best, near = math.inf, 0
            if tree is not None:
                best, near = tree.query(sample)
            for k in range(indexed, len(nodes)):
                dk = dist(nodes[k], sample)
                if dk < best:
                    best, near = dk, k
            frm = nodes[near]
            dd = dist(frm, sample)
            if dd < 1e-9:
                continue
            new = lerp(frm, sample, RRT_STEP_M / dd) if dd > RRT_STEP_M else tuple(sample)
            if not free(frm, new):
                continue
            nodes.append(new)
            parent.append(int(near))
            if len(nodes) - indexed > 32:
                tree, indexed = self.kdtree(np.array(nodes)), len(nodes)
            if dist(new, goal) <= RRT_STEP_M and free(new, goal):
                last = len(nodes) - 1
        if last is None:
            return None, f"no path after {self.MAX_ITERATIONS} iterations"
        path, i = [tuple(goal)], last
        while True:
            path.append(nodes[i])
            if i == 0:
                break
            i = parent[i]
        path.reverse()
        for _ in range(SHORTCUT_ATTEMPTS):
            if len(path) < 3:
                break
            i = int(rng.integers(0, len(path) - 2))
            j = int(rng.integers(i + 2, len(path)))
            if free(path[i], path[j]):
                del path[i + 1 : j]
        return path, ""


# ---------------------------------------------------------------------------------------
# The planner (src/planner.rs, `underactuated`, without an ensemble).


def plan(sc, seed, time_limit_s, use_ompl=True):
    t0 = time.perf_counter()
    deadline = t0 + time_limit_s
    timings = dict(rollouts_s=0.0, rrt_s=0.0, verify_s=0.0, total_s=0.0)
    res = dict(
        method="underactuated",
        seed=seed,
        success=False,
        failure=None,
        rollouts=0,
        rollouts_robot_contact=0,
        rollout_steps=0,
        batches=0,
        verifications=0,
        sim_steps=0,
        timings=timings,
    )
    rng = np.random.default_rng(seed)
    sampler = Sampler(sc, rng)
    if use_ompl:
        ou.RNG.setSeed(seed + 1)  # OMPL refuses seed 0
        rrt = Rrt(sc)
    else:
        rrt = PlainRrt(sc, np.random.default_rng([seed, 1]))
    d = mujoco.MjData(sc.model)
    tol = sc.tol
    margin = INITIAL_MARGIN_FRACTION * tol
    last = ""
    done = False
    for _ in range(MAX_BATCHES):
        if time.perf_counter() >= deadline:
            res["failure"] = "time limit"
            break
        t = time.perf_counter()
        batch = sampler.next_batch()
        if batch is None:
            res["failure"] = "no pseudo goal can be sampled"
            break
        res["batches"] += 1
        # The batch in index order, stopping at its first accepted candidate.
        outcomes = []
        for c in batch:
            o = rollout(sc, d, c, deadline)
            outcomes.append(o)
            if o.within(tol - margin, tol):
                break
        batch = batch[: len(outcomes)]
        res["rollouts"] += len(outcomes)
        res["rollout_steps"] += sum(o.steps for o in outcomes)
        res["rollouts_robot_contact"] += sum(o.status == ROBOT_CONTACT for o in outcomes)
        timings["rollouts_s"] += time.perf_counter() - t
        ok = [i for i in range(len(batch)) if outcomes[i].within(tol - margin, tol)]
        ok.sort(key=lambda i: (outcomes[i].tip_error, i))
        for i in ok:
            if res["verifications"] >= MAX_VERIFICATIONS:
                break
            if not outcomes[i].within(tol - margin, tol):
                continue
            c = batch[i]
            t = time.perf_counter()
            path, why = rrt.plan(sc.start, c.p, deadline)
            timings["rrt_s"] += time.perf_counter() - t
            if path is None:
                last = f"RRT to the pseudo goal failed: {why}"
                continue
            t = time.perf_counter()
            v, rows = verify(sc, d, path, c, deadline)
            timings["verify_s"] += time.perf_counter() - t
            res["verifications"] += 1
            res["sim_steps"] = len(rows)
            gap = dist(v.tip, outcomes[i].tip) if v.tip is not None else math.inf
            if gap < tol:
                margin = min(max(margin, 1.25 * gap), 0.5 * tol)
            res.update(
                pseudo_goal=list(c.p),
                via_points=[list(w) for w in c.via],
                transfer_speed_mps=c.speed,
                waypoints=[list(p) for p in path + c.via + [c.g]],
                final_tip=None if v.tip is None else list(v.tip),
                final_base=None if v.base is None else list(v.base),
                tip_error_m=v.tip_error if math.isfinite(v.tip_error) else None,
                base_error_m=v.base_error if math.isfinite(v.base_error) else None,
                final_status=v.status,
            )
            if v.within(tol, tol):
                res["success"] = True
                done = True
                break
            last = f"the whole-plan simulation missed ({v.status}, tip error {v.tip_error:.3f} m)"
        if done or res["verifications"] >= MAX_VERIFICATIONS:
            break
        sampler.update(batch, outcomes, tol)
    res["accept_margin_m"] = margin
    if not res["success"] and res["failure"] is None:
        res["failure"] = (
            f"no verified plan after {res['rollouts']} rollouts in {res['batches']} batches"
            f" and {res['verifications']} whole-plan simulations; {last}"
        )
    timings["total_s"] = time.perf_counter() - t0
    return res


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("scene")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--time-limit", type=float, default=60.0)
    ap.add_argument(
        "--rrt",
        choices=["ompl", "plain"],
        default="ompl" if HAVE_OMPL else "plain",
        help="OMPL's RRT (default when OMPL imports) or the plain numpy/scipy RRT",
    )
    ap.add_argument("--check", action="store_true", help="load the scene, print its facts, exit")
    a = ap.parse_args()
    if a.rrt == "ompl" and not HAVE_OMPL:
        print("error: OMPL does not import here; use --rrt plain", file=sys.stderr)
        os._exit(2)
    try:
        sc = Scene(a.scene)
    except (SceneError, ValueError) as e:
        print(f"error: {a.scene}: {e}", file=sys.stderr)
        sys.stdout.flush()
        os._exit(2)
    if a.check:
        balls = ", ".join(f"r {r:.3f} m at {tuple(round(float(v), 3) for v in off)}" for off, r in sc.carrier_balls)
        print(f"{a.scene}: the part reaches {sc.reach:.3f} m from X_a; carrier balls: {balls}; RRT: {a.rrt}")
        sys.stdout.flush()
        os._exit(0)
    try:
        res = plan(sc, a.seed, a.time_limit, use_ompl=a.rrt == "ompl")
    except Exception:  # a bug, not a failed plan: exit 3, not 1
        traceback.print_exc()
        sys.stderr.flush()
        os._exit(3)
    res.update(
        scene=a.scene,
        goal_tip=list(sc.goal_tip),
        actuated_goal=list(sc.goal_base),
        tolerance_m=sc.tol,
        reach_m=sc.reach,
        mujoco_version=mujoco.__version__,
        rrt=a.rrt,
        ompl_version=importlib.metadata.version("ompl") if HAVE_OMPL else None,
        python_version=sys.version.split()[0],
        timestep_s=sc.dt,
    )
    print(json.dumps(res, indent=2))
    sys.stdout.flush()
    # os._exit: skip the interpreter's teardown, where OMPL's nanobind bindings print
    # reference-leak warnings that are no concern of a one-shot process.
    os._exit(0 if res["success"] else 1)


if __name__ == "__main__":
    main()
