"""ZonesEnv: a MuJoCo point robot among coloured zones (the DeepLTL / PPO-LTL "Zones" tasks).

A self-contained re-implementation on the ``mujoco`` bindings (no safety-gymnasium):
a planar point robot in a walled square arena with coloured circular zones on the
floor and a Safety-Gymnasium-style *Goal* task (dense distance reward plus a bonus
for reaching a goal that then moves).  The env labels itself (see
:mod:`ltlmon_rl.envs`): ``propositions`` and ``labels()``.

Use :func:`ltlmon_rl.envs.register_envs` (``import ltlmon_rl`` calls it) and ``gymnasium.make("ltlmon_rl/Zones-v0")`` for the
1000-step version, or construct :class:`ZonesEnv` directly.
"""

from __future__ import annotations

import math
import os

# The GL backend is chosen when mujoco is imported; EGL renders headless.
os.environ.setdefault("MUJOCO_GL", "egl")

from collections.abc import Iterable  # noqa: E402
from typing import Any  # noqa: E402

import gymnasium  # noqa: E402
import mujoco  # noqa: E402
import numpy as np  # noqa: E402
from gymnasium import spaces  # noqa: E402

MAX_EPISODE_STEPS = 1000

COLOURS: tuple[str, ...] = ("green", "yellow", "blue", "magenta")
_RGBA = {
    "green": (0.1, 0.8, 0.1, 1.0),
    "yellow": (0.95, 0.85, 0.05, 1.0),
    "blue": (0.1, 0.3, 0.95, 1.0),
    "magenta": (0.85, 0.1, 0.85, 1.0),
    "red": (0.9, 0.15, 0.1, 1.0),
    "cyan": (0.1, 0.85, 0.85, 1.0),
    "orange": (1.0, 0.5, 0.0, 1.0),
    "white": (0.95, 0.95, 0.95, 1.0),
}
_GOAL_RGBA = (0.15, 0.9, 0.9, 0.45)

# Robot dynamics (see ZonesEnv docstring): mass 1 kg, viscous slide damping 2 N·s/m
# (time constant 0.5 s), full throttle 2.5 N -> terminal speed 1.25 m/s;
# yaw inertia 0.005 kg·m², damping 0.02 N·m·s, full steering 0.06 N·m -> 3 rad/s.
ROBOT_RADIUS = 0.1
ROBOT_MASS = 1.0
SLIDE_DAMPING = 2.0
MAX_THRUST = 2.5
YAW_INERTIA = 0.005
YAW_DAMPING = 0.02
MAX_TORQUE = 0.06
TIMESTEP = 0.002
#: MuJoCo's per-MjData arena: the default is about 13 MB per env, while this model never
#: uses more than a few KiB.  (Copying MjData still costs ~0.7 ms in the Python bindings
#: whatever the arena, which is why the shields restore snapshots instead of copying.)
ARENA_BYTES = "256K"
#: what :meth:`ZonesEnv.snapshot` saves of the physics: everything mj_step reads
_PHYSICS_STATE = mujoco.mjtState.mjSTATE_INTEGRATION


def _model_xml(n_zones: int, wall_size: float, zone_radius: float, goal_radius: float,
               zone_rgba: list[tuple[float, ...]]) -> str:
    """MJCF of the arena; zone and goal positions are set per episode via ``model.geom_pos``."""
    half = wall_size + 0.1                      # floor / wall extent
    wall_t, wall_h = 0.05, 0.15                 # wall half-thickness, half-height
    off = wall_size + wall_t                    # wall centre: inner face at ±wall_size
    zones = "\n".join(
        f'    <geom name="zone{i}" type="cylinder" size="{zone_radius} 0.002" pos="0 0 0.002" '
        f'rgba="{" ".join(map(str, zone_rgba[i]))}" contype="0" conaffinity="0" group="1"/>'
        for i in range(n_zones))
    walls = "\n".join(
        f'    <geom name="wall_{name}" type="box" pos="{x} {y} {wall_h}" size="{sx} {sy} {wall_h}" '
        f'rgba="0.45 0.45 0.5 1" contype="1" conaffinity="1"/>'
        for name, x, y, sx, sy in [("east", off, 0, wall_t, half), ("west", -off, 0, wall_t, half),
                                   ("north", 0, off, half, wall_t), ("south", 0, -off, half, wall_t)])
    cam_height = 1.1 * half / np.tan(np.radians(22.5))
    return f"""
<mujoco model="ltlmon_zones">
  <compiler angle="radian"/>
  <option timestep="{TIMESTEP}" integrator="implicitfast"/>
  <size memory="{ARENA_BYTES}"/>
  <visual>
    <quality shadowsize="0"/>
    <headlight ambient="0.35 0.35 0.35" diffuse="0.3 0.3 0.3" specular="0 0 0"/>
    <global offwidth="1024" offheight="1024"/>
  </visual>
  <worldbody>
    <light directional="true" pos="0 0 5" dir="0 0 -1" castshadow="false" diffuse="0.4 0.4 0.4"/>
    <camera name="top" pos="0 0 {cam_height:.3f}" xyaxes="1 0 0 0 1 0" fovy="45"/>
    <geom name="floor" type="plane" size="{half} {half} 0.1" rgba="0.85 0.85 0.85 1"
          contype="0" conaffinity="0"/>
{walls}
{zones}
    <geom name="goal" type="cylinder" size="{goal_radius} 0.003" pos="0 0 0.003"
          rgba="{" ".join(map(str, _GOAL_RGBA))}" contype="0" conaffinity="0" group="1"/>
    <body name="robot" pos="0 0 {ROBOT_RADIUS}">
      <joint name="x" type="slide" axis="1 0 0" damping="{SLIDE_DAMPING}"/>
      <joint name="y" type="slide" axis="0 1 0" damping="{SLIDE_DAMPING}"/>
      <joint name="yaw" type="hinge" axis="0 0 1" damping="{YAW_DAMPING}"/>
      <inertial pos="0 0 0" mass="{ROBOT_MASS}" diaginertia="{YAW_INERTIA} {YAW_INERTIA} {YAW_INERTIA}"/>
      <geom name="robot" type="sphere" size="{ROBOT_RADIUS}" rgba="0.9 0.2 0.1 1"
            contype="1" conaffinity="1"/>
      <geom name="robot_nose" type="box" pos="{0.8 * ROBOT_RADIUS} 0 {0.6 * ROBOT_RADIUS}"
            size="{0.5 * ROBOT_RADIUS} {0.2 * ROBOT_RADIUS} {0.2 * ROBOT_RADIUS}" rgba="0.1 0.1 0.1 1"
            contype="0" conaffinity="0"/>
      <site name="robot" pos="0 0 0" size="0.01"/>
    </body>
  </worldbody>
  <actuator>
    <motor name="throttle" site="robot" gear="{MAX_THRUST} 0 0 0 0 0" ctrllimited="true" ctrlrange="-1 1"/>
    <motor name="steering" joint="yaw" gear="{MAX_TORQUE}" ctrllimited="true" ctrlrange="-1 1"/>
  </actuator>
</mujoco>
"""


class ZonesEnv(gymnasium.Env):
    """Point robot, coloured zones and a moving goal in a walled square arena (MuJoCo).

    **Layout** (resampled on every ``reset`` from ``self.np_random``): ``zones_per_colour``
    circular zones (radius ``zone_radius``) of each colour in ``colours`` (default 2 each of
    green, yellow, blue, magenta; radius 0.4), centres uniform in ``±placement_extent``
    (2.5) without overlapping each other; walls with inner faces at ``±wall_size`` (3.5).
    The robot (a sphere of radius 0.1) starts at a uniform position in ``±placement_extent``
    not touching a zone, with uniform heading.  The goal (radius ``goal_radius``, 0.3) is
    placed uniformly in ``±placement_extent``, not overlapping a zone and at least
    ``goal_min_distance`` (1.0) from the robot.  Zones and goal are visual only (no collision).

    **Blocked starts** (``blocked_start``, default 0): with this probability an episode's
    first goal is placed at least ``2 · goal_min_distance`` from the robot and the first
    zone of ``blocking_colour`` ("blue") is moved onto the middle of the straight line
    between them, so that going straight for the goal crosses it.  The experiments use 0.5
    (env ``zones-blocked`` of :data:`ltlmon_rl.registry.ENVS`): on the paper's rule
    ``!blue U green`` a greedy goal-seeker then pays in violations what a complying one
    pays in detours.  ``info["blocked_start"]`` says which episodes were blocked; a start pose
    given in ``reset(options=...)`` is never blocked.

    **Green starts** (``green_start``, default 0): with this probability the robot starts at
    the centre of the first green zone instead of a free position, so that on ``!blue W
    green`` blue is allowed from the first step.  Together with blocked starts this prices
    the rule's *memory*: a policy that remembers the green visit goes straight through the
    blue zone in the way, one charged by a memoryless monitor (``G !blue``) must go around.
    ``info["green_start"]`` says which episodes started in green; a start pose given in
    ``reset(options=...)`` overrides it.

    **Dynamics**: planar joints (slide x, slide y, hinge yaw); mass 1 kg, viscous damping
    2 N·s/m on the slides (so the robot drifts sideways briefly when turning), 0.02 N·m·s on yaw.
    Physics timestep 0.002 s, ``frame_skip`` 10 -> one env step = 0.02 s (50 Hz).

    **Action** ``Box(-1, 1, (2,))`` = (throttle, steering): throttle × 2.5 N of force along the
    heading (negative = reverse; terminal speed 1.25 m/s, about 1.23 m/s after 2 s), steering ×
    0.06 N·m of yaw torque (positive = counter-clockwise; terminal yaw rate 3 rad/s).

    **Observation** (float32, ``observation_layout`` maps names to slices; default sizes):

    * ``body`` (5): forward velocity, lateral (leftward) velocity [m/s], yaw rate [rad/s]
      (clipped to ``±MAX_VELOCITY``), sin(heading), cos(heading);
    * ``lidar_<colour>`` (16 each, in ``colours`` order): bin ``i`` covers directions
      ``[i, i+1) · 2π/16`` counter-clockwise from the heading (bin 0 starts straight ahead);
      value = max over that colour's zones whose centre lies in the bin of
      ``max(0, 1 - distance / lidar_range)`` (``lidar_range`` 8.0, so the whole arena is seen);
    * ``walls`` (4): distances from the robot centre to the east (+x), west (−x), north (+y)
      and south (−y) wall faces divided by the arena width ``2 · wall_size``, in [0, 1];
    * ``lidar_goal`` (16): the same lidar for the goal centre.

    **Reward** (Safety-Gymnasium Goal task): ``(previous − current goal distance) ·
    reward_distance``, plus ``reward_goal`` when the robot centre enters the goal region, after
    which the goal moves to a new free position; plus ``wall_penalty`` on every step with wall
    contact, which ends the episode when ``terminate_on_wall``.

    **Propositions**: one per colour (robot centre inside a zone of that colour), ``"wall"``
    (robot centre closer than ``ROBOT_RADIUS + wall_margin`` to a wall face, or a MuJoCo
    contact with a wall) and ``"goal"`` (robot centre in the goal region; labels are taken
    at the end of the step's physics, before the goal relocates, so ``"goal"`` is true on
    the step the goal is reached).  ``info`` has ``labels``, ``goal_reached`` and
    ``goal_distance``.
    """

    metadata = {"render_modes": ["rgb_array"], "render_fps": 50}
    #: bound of the velocity sensors (m/s, rad/s); the robot's top speeds are 1.25 m/s and 3 rad/s
    MAX_VELOCITY = 10.0

    def __init__(self, render_mode: str | None = None, *,
                 colours: tuple[str, ...] = COLOURS, zones_per_colour: int = 2,
                 zone_radius: float = 0.4, placement_extent: float = 2.5, wall_size: float = 3.5,
                 goal_radius: float = 0.3, goal_min_distance: float = 1.0,
                 reward_distance: float = 1.0, reward_goal: float = 1.0,
                 wall_penalty: float = -1.0, terminate_on_wall: bool = True, wall_margin: float = 0.05,
                 blocked_start: float = 0.0, blocking_colour: str = "blue", green_start: float = 0.0,
                 lidar_bins: int = 16, lidar_range: float = 8.0, frame_skip: int = 10,
                 render_width: int = 480, render_height: int = 480) -> None:
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(f"unsupported render_mode {render_mode!r}; use 'rgb_array' or None")
        unknown = [c for c in colours if c not in _RGBA]
        if unknown:
            raise ValueError(f"unknown colours {unknown}; choose from {sorted(_RGBA)}")
        if len(set(colours)) != len(colours) or {"wall", "goal"} & set(colours):
            raise ValueError("colours must be distinct and not 'wall' or 'goal'")
        if not 0.0 <= blocked_start <= 1.0:
            raise ValueError(f"blocked_start is a probability in [0, 1], not {blocked_start!r}")
        if blocked_start and blocking_colour not in colours:
            raise ValueError(f"blocking_colour {blocking_colour!r} is not one of the colours {list(colours)}")
        if not 0.0 <= green_start <= 1.0:
            raise ValueError(f"green_start is a probability in [0, 1], not {green_start!r}")
        if green_start and "green" not in colours:
            raise ValueError(f"green_start needs a green zone among the colours {list(colours)}")
        self.render_mode = render_mode
        self.colours = tuple(colours)
        self.blocked_start = blocked_start
        self.blocking_colour = blocking_colour
        self.green_start = green_start
        self.zones_per_colour = zones_per_colour
        self.zone_radius = zone_radius
        self.placement_extent = placement_extent
        self.wall_size = wall_size
        self.goal_radius = goal_radius
        self.goal_min_distance = goal_min_distance
        self.reward_distance = reward_distance
        self.reward_goal = reward_goal
        self.wall_penalty = wall_penalty
        self.terminate_on_wall = terminate_on_wall
        self.wall_margin = wall_margin
        self.lidar_bins = lidar_bins
        self.lidar_range = lidar_range
        self.frame_skip = frame_skip
        self.render_width, self.render_height = render_width, render_height
        self.propositions: tuple[str, ...] = (*self.colours, "wall", "goal")

        n_colours = len(self.colours)
        self.n_zones = n_colours * zones_per_colour
        #: colour index of each zone (zones are stored grouped by colour)
        self.zone_colour_index = np.repeat(np.arange(n_colours), zones_per_colour)
        rgba = [_RGBA[self.colours[c]] for c in self.zone_colour_index]
        self.model = mujoco.MjModel.from_xml_string(
            _model_xml(self.n_zones, wall_size, zone_radius, goal_radius, rgba))
        self.data = mujoco.MjData(self.model)
        gid = lambda name: mujoco.mj_name2id(self.model, mujoco.mjtObj.mjOBJ_GEOM, name)  # noqa: E731
        self._zone_geoms = np.array([gid(f"zone{i}") for i in range(self.n_zones)])
        self._goal_geom = gid("goal")
        self._wall_geoms = np.array([gid(f"wall_{n}") for n in ("east", "west", "north", "south")])
        self.dt = self.model.opt.timestep * frame_skip
        self._state_size = mujoco.mj_stateSize(self.model, _PHYSICS_STATE)

        self.action_space = spaces.Box(-1.0, 1.0, shape=(2,), dtype=np.float32)
        sizes = [("body", 5), *((f"lidar_{c}", lidar_bins) for c in self.colours),
                 ("walls", 4), ("lidar_goal", lidar_bins)]
        self.observation_layout: dict[str, slice] = {}
        start = 0
        for name, size in sizes:
            self.observation_layout[name] = slice(start, start + size)
            start += size
        low = np.zeros(start, dtype=np.float32)
        high = np.ones(start, dtype=np.float32)
        low[0:3], high[0:3] = -self.MAX_VELOCITY, self.MAX_VELOCITY   # velocities (clipped)
        low[3:5] = -1.0                                                 # sin, cos
        self.observation_space = spaces.Box(low, high, dtype=np.float32)

        # Episode state (filled by reset).
        self.zone_centres = np.zeros((self.n_zones, 2))
        self.goal_position = np.zeros(2)
        self._centres = np.zeros((self.n_zones + 1, 2))   # zones then goal
        self._boundary_radii = np.append(np.full(self.n_zones, zone_radius), goal_radius)   # same rows
        self._watch_cache: dict[frozenset[str], np.ndarray] = {}
        self._prev_goal_distance = 0.0
        self.blocked = False
        self.started_in_green = False
        self.resets = 0   # episodes started, so that scripted controllers see a new one begin
        self._labels: dict[str, bool] = dict.fromkeys(self.propositions, False)
        self._obs = np.zeros(start, dtype=np.float32)
        self._observing = True          # False in a shield's lookahead twin (predict_only)
        self._bin_scale = lidar_bins / (2 * np.pi)
        self._rows = np.arange(self.n_zones + 1)
        self._renderer: Any = None

    # ------------------------------------------------------------------ state access
    @property
    def robot_position(self) -> np.ndarray:
        """Robot centre (x, y) in metres (a copy)."""
        return self.data.qpos[0:2].copy()

    @property
    def robot_heading(self) -> float:
        """Robot yaw in radians (counter-clockwise from +x)."""
        return float(self.data.qpos[2])

    def zone_centres_of(self, colour: str) -> np.ndarray:
        """Centres (k, 2) of the zones of ``colour``."""
        return self.zone_centres[self.zone_colour_index == self.colours.index(colour)].copy()

    def labels(self) -> dict[str, bool]:
        """Truth of every proposition in the current state."""
        return dict(self._labels)

    # ------------------------------------------------------------------ layout sampling
    def _uniform_point(self, ok: Any, tries: int = 64, rounds: int = 100) -> np.ndarray | None:
        e = self.placement_extent
        for _ in range(rounds):
            cand = self.np_random.uniform(-e, e, size=(tries, 2))
            good = np.flatnonzero(ok(cand))
            if good.size:
                return cand[good[0]]
        return None

    def _sample_zones(self) -> np.ndarray:
        for _ in range(100):
            centres: list[np.ndarray] = []
            for _ in range(self.n_zones):
                placed = np.array(centres).reshape(-1, 2)
                p = self._uniform_point(lambda c, placed=placed: np.all(
                    np.linalg.norm(c[:, None] - placed[None], axis=-1) >= 2 * self.zone_radius, axis=1))
                if p is None:
                    break
                centres.append(p)
            else:
                return np.array(centres).reshape(self.n_zones, 2)
        raise RuntimeError("could not place the zones without overlap; use fewer or smaller zones")

    def _free_for_robot(self, c: np.ndarray) -> np.ndarray:
        d = np.linalg.norm(c[:, None] - self.zone_centres[None], axis=-1)
        return np.all(d >= self.zone_radius + ROBOT_RADIUS, axis=1)

    def _goal_ok(self, robot_xy: np.ndarray, min_distance: float) -> Any:
        """Vectorised test of goal candidates: clear of every zone, far enough from the robot."""
        def ok(c: np.ndarray) -> np.ndarray:
            d = np.linalg.norm(c[:, None] - self.zone_centres[None], axis=-1)
            return (np.all(d >= self.zone_radius + self.goal_radius, axis=1)
                    & (np.linalg.norm(c - robot_xy, axis=1) >= min_distance))
        return ok

    def _sample_goal(self, robot_xy: np.ndarray) -> np.ndarray:
        p = self._uniform_point(self._goal_ok(robot_xy, self.goal_min_distance))
        if p is None:
            raise RuntimeError("could not place the goal")
        return p

    def _block(self, robot_xy: np.ndarray) -> np.ndarray | None:
        """Place a goal far from the robot and move the first ``blocking_colour`` zone onto
        the middle of the way there; returns the goal, or None where this layout leaves no
        room for it (the episode then starts unblocked).  Zones stay apart, the robot and
        the goal stay outside every zone."""
        first = int(np.flatnonzero(self.zone_colour_index == self.colours.index(self.blocking_colour))[0])
        others = np.delete(self.zone_centres, first, axis=0)
        for _ in range(100):
            goal = self._uniform_point(self._goal_ok(robot_xy, 2 * self.goal_min_distance))
            if goal is None:
                return None
            middle = (robot_xy + goal) / 2
            if (np.all(np.linalg.norm(others - middle, axis=1) >= 2 * self.zone_radius)
                    and np.linalg.norm(goal - middle) >= self.zone_radius + self.goal_radius
                    and np.linalg.norm(robot_xy - middle) >= self.zone_radius + ROBOT_RADIUS):
                self.zone_centres[first] = middle
                self._centres[:-1] = self.zone_centres
                self.model.geom_pos[self._zone_geoms, :2] = self.zone_centres
                return goal
        return None

    def _set_goal(self, xy: np.ndarray) -> None:
        self.goal_position = np.asarray(xy, dtype=float).copy()
        self._centres[-1] = self.goal_position
        self.model.geom_pos[self._goal_geom, :2] = self.goal_position

    # ------------------------------------------------------------------ gymnasium API
    def reset(self, *, seed: int | None = None,
              options: dict[str, Any] | None = None) -> tuple[np.ndarray, dict[str, Any]]:
        """Sample a new layout.  ``options={"robot_pose": (x, y, yaw)}`` fixes the start pose."""
        super().reset(seed=seed)
        self.resets += 1
        self.zone_centres = self._sample_zones()
        self._centres[:-1] = self.zone_centres
        self.model.geom_pos[self._zone_geoms, :2] = self.zone_centres
        pose = (options or {}).get("robot_pose")
        # drawn only where the option is on, so that other layouts keep their random streams
        self.started_in_green = (pose is None and bool(self.green_start)
                                 and self.np_random.random() < self.green_start)
        if pose is not None:
            x, y, yaw = (float(v) for v in pose)
        elif self.started_in_green:
            (x, y), yaw = self.zone_centres_of("green")[0], float(self.np_random.uniform(-np.pi, np.pi))
        else:
            p = self._uniform_point(self._free_for_robot)
            if p is None:
                raise RuntimeError("could not place the robot")
            (x, y), yaw = p, float(self.np_random.uniform(-np.pi, np.pi))
        mujoco.mj_resetData(self.model, self.data)
        self.data.qpos[:] = (x, y, yaw)
        mujoco.mj_forward(self.model, self.data)
        robot_xy = np.array([x, y])
        self.blocked = bool(self.blocked_start) and self.np_random.random() < self.blocked_start
        goal = self._block(robot_xy) if self.blocked and pose is None else None
        self.blocked = goal is not None
        self._set_goal(goal if goal is not None else self._sample_goal(robot_xy))
        self._prev_goal_distance = float(np.linalg.norm(self.goal_position - robot_xy))
        dist = self._update_labels()
        self._write_obs(dist)
        return self._obs.copy(), {"labels": self.labels(), "goal_reached": False,
                                  "goal_distance": self._prev_goal_distance, "blocked_start": self.blocked,
                                  "green_start": self.started_in_green}

    def step(self, action: np.ndarray) -> tuple[np.ndarray, float, bool, bool, dict[str, Any]]:
        """Apply (throttle, steering) for ``frame_skip`` physics steps; values outside
        [-1, 1] are clipped, NaN or infinite ones refused (MuJoCo would integrate them
        into an unstable simulation and a silent reward of 0)."""
        # plain floats: np.asarray + np.isfinite + np.clip cost 6 µs, 6% of a step
        if np.shape(action) != (2,) or not (math.isfinite(action[0]) and math.isfinite(action[1])):
            raise ValueError(f"ZonesEnv action must be 2 finite numbers (throttle, steering), got {action!r}")
        throttle, steering = float(action[0]), float(action[1])
        self.data.ctrl[0] = min(1.0, max(-1.0, throttle))
        self.data.ctrl[1] = min(1.0, max(-1.0, steering))
        mujoco.mj_step(self.model, self.data, nstep=self.frame_skip)
        dist = self._update_labels()
        goal_distance = float(dist[-1])
        reward = (self._prev_goal_distance - goal_distance) * self.reward_distance
        goal_reached = self._labels["goal"]
        if goal_reached:
            reward += self.reward_goal
            robot_xy = self.data.qpos[0:2].copy()
            self._set_goal(self._sample_goal(robot_xy))
            dist[-1] = goal_distance = float(np.linalg.norm(self.goal_position - robot_xy))
        self._prev_goal_distance = goal_distance
        terminated = False
        if self._labels["wall"]:
            reward += self.wall_penalty
            terminated = self.terminate_on_wall
        if self._observing:
            self._write_obs(dist)
        info = {"labels": self.labels(), "goal_reached": goal_reached, "goal_distance": goal_distance}
        return self._obs.copy(), float(reward), terminated, False, info

    # ------------------------------------------------------------------ sensing
    def _update_labels(self) -> np.ndarray:
        """Recompute the labels; return distances from the robot to the zone and goal centres."""
        qpos = self.data.qpos
        x, y = qpos[0], qpos[1]
        rel = self._centres - (x, y)
        dist = np.sqrt(rel[:, 0] ** 2 + rel[:, 1] ** 2)
        inside = (dist[:-1] < self.zone_radius).reshape(len(self.colours), self.zones_per_colour).any(axis=1)
        labels = dict(zip(self.colours, inside.tolist()))
        w = self.wall_size
        clearance = min(w - abs(x), w - abs(y))
        wall = clearance < ROBOT_RADIUS + self.wall_margin
        if not wall and self.data.ncon:
            geoms = self.data.contact.geom[: self.data.ncon]
            wall = bool(np.isin(geoms, self._wall_geoms).any())
        labels["wall"] = bool(wall)
        labels["goal"] = bool(dist[-1] <= self.goal_radius)
        self._labels = labels
        return dist

    def _write_obs(self, dist: np.ndarray) -> None:
        obs, qpos, qvel = self._obs, self.data.qpos, self.data.qvel
        x, y, yaw = qpos[0], qpos[1], qpos[2]
        s, c = np.sin(yaw), np.cos(yaw)
        vx, vy = qvel[0], qvel[1]
        vmax = self.MAX_VELOCITY
        obs[0:3] = np.clip((c * vx + s * vy, -s * vx + c * vy, qvel[2]), -vmax, vmax)
        obs[3:5] = (s, c)
        rel = self._centres - (x, y)      # goal may have moved since _update_labels
        angle = np.arctan2(rel[:, 1], rel[:, 0]) - yaw
        bins = (np.mod(angle, 2 * np.pi) * self._bin_scale).astype(np.intp) % self.lidar_bins
        closeness = np.maximum(0.0, 1.0 - dist / self.lidar_range)
        hits = np.zeros((self.n_zones + 1, self.lidar_bins))
        hits[self._rows, bins] = closeness
        n_lidar = len(self.colours) * self.lidar_bins
        obs[5:5 + n_lidar] = hits[:-1].reshape(len(self.colours), self.zones_per_colour,
                                               self.lidar_bins).max(axis=1).ravel()
        w2 = 2 * self.wall_size
        obs[5 + n_lidar:9 + n_lidar] = np.clip(
            ((self.wall_size - x) / w2, (self.wall_size + x) / w2,
             (self.wall_size - y) / w2, (self.wall_size + y) / w2), 0.0, 1.0)
        obs[9 + n_lidar:] = hits[-1]

    # ------------------------------------------------------------------ lookahead
    def labels_fixed_for(self, steps: int, propositions: Iterable[str] | None = None,
                         action: np.ndarray | None = None) -> bool:
        """True only if no sequence of actions (or ``action`` repeated, when given) can
        change a label in ``propositions`` (default: all), or end the episode, within
        the next ``steps`` steps; the shields then need not simulate them.

        Conservative: with thrust at most ``F`` (``MAX_THRUST``, or ``action``'s
        throttle share of it) against viscous damping ``c`` the robot's speed obeys
        ``d|v|/dt <= (F - c |v|) / m``, so it stays below ``u(t) = v_T + (v_0 - v_T)
        e^(-t/τ)`` (``v_T = F / c``, ``τ = m / c``) and the distance covered in ``t`` below
        the integral of ``u`` (plus 5% and 1 cm for the integrator); walls are the only
        contacts and are kept out of that reach too.  With no throttle at all (``action``
        a stop) the reach is a segment along the velocity, not a disc: a robot coasting
        past a zone keeps its labels.
        Every label boundary that matters (the circles of the zones of a watched colour
        and of the goal, the wall threshold; wall contact when it ends the episode)
        must lie farther away, and the stored labels must be what the geometry says now
        (``goal`` is true on the step the goal is reached, before the goal moves).
        """
        watched = set(self._labels) if propositions is None else set(propositions)
        qpos, qvel = self.data.qpos, self.data.qvel
        thrust = MAX_THRUST if action is None else MAX_THRUST * min(1.0, abs(float(action[0])))
        v0, vt, tau = math.hypot(qvel[0], qvel[1]), thrust / SLIDE_DAMPING, ROBOT_MASS / SLIDE_DAMPING
        t = steps * self.dt
        reach = 1.05 * (vt * t + (v0 - vt) * tau * (1.0 - math.exp(-t / tau))) + 0.01
        x, y = qpos[0], qpos[1]
        rel = self._centres - (x, y)
        dist = np.sqrt(rel[:, 0] ** 2 + rel[:, 1] ** 2)
        if thrust == 0.0 and v0 > 0.0:
            # Coasting (the shields' stop): no force but the damping, which slows x and y
            # alike, so the robot slides along a segment of its velocity's direction,
            # ``reach`` long at most; a circle's label holds if the segment stays clear of
            # it, or inside it (a disc is convex), by a margin for the integrator.
            margin = 0.01 + 0.05 * reach
            ux, uy = qvel[0] / v0, qvel[1] / v0
            along = np.clip(rel[:, 0] * ux + rel[:, 1] * uy, 0.0, reach)
            gap = np.hypot(rel[:, 0] - along * ux, rel[:, 1] - along * uy)   # centre to segment
            end = np.hypot(rel[:, 0] - reach * ux, rel[:, 1] - reach * uy)   # centre to its far end
            radii = self._boundary_radii
            near = (gap <= radii + margin) & ~((dist < radii - margin) & (end < radii - margin))
            ends = ((x, y), (x + reach * ux, y + reach * uy))
            slack = margin
        else:
            near = np.abs(dist - self._boundary_radii) <= reach
            ends, slack = ((x, y),), reach
        if np.any(near & self._watch_mask(watched)):
            return False
        if "wall" in watched or self.terminate_on_wall:
            # (the arena is convex: a segment's least clearance is at one of its ends)
            clearance = min(min(self.wall_size - abs(ex), self.wall_size - abs(ey)) for ex, ey in ends)
            if clearance - max(ROBOT_RADIUS, ROBOT_RADIUS + self.wall_margin) <= slack or self._labels["wall"]:
                return False
        inside = (dist[:-1] < self.zone_radius).reshape(len(self.colours), self.zones_per_colour).any(axis=1)
        now = dict(zip(self.colours, inside.tolist()), wall=False, goal=bool(dist[-1] <= self.goal_radius))
        return all(now[p] == self._labels[p] for p in watched if p in now)

    def _watch_mask(self, watched: set[str]) -> np.ndarray:
        """Which rows of ``_centres`` (zones by colour, then the goal) belong to ``watched``."""
        key = frozenset(watched)
        if self._watch_cache.get(key) is None:
            colours = np.repeat([c in watched for c in self.colours], self.zones_per_colour)
            self._watch_cache[key] = np.append(colours, "goal" in watched)
        return self._watch_cache[key]

    def predict_only(self) -> None:
        """From now on this copy is stepped for its labels, rewards and episode ends only
        (a shield's lookahead twin, :mod:`ltlmon_rl.wrappers.shield`): ``step`` leaves the
        observation as it was instead of computing the lidar (8% of a shielded training
        step on Zones); :meth:`restore` and ``reset`` still write it."""
        self._observing = False

    def snapshot(self) -> tuple:
        """Everything another ``ZonesEnv`` with the same constructor arguments needs
        to continue exactly like this one (see :meth:`restore`); the shields use it
        instead of ``copy.deepcopy``, which costs milliseconds for MuJoCo data."""
        physics = np.empty(self._state_size)
        mujoco.mj_getState(self.model, self.data, physics, _PHYSICS_STATE)
        rng = self._np_random.bit_generator.state if self._np_random is not None else None
        return (physics, self.zone_centres.copy(), self.goal_position.copy(), self._prev_goal_distance,
                dict(self._labels), self._obs.copy(), rng)

    def restore(self, snapshot: tuple) -> None:
        """Load a :meth:`snapshot` taken from this env or an identically built one."""
        physics, zones, goal, prev_distance, labels, obs, rng = snapshot
        mujoco.mj_setState(self.model, self.data, physics, _PHYSICS_STATE)
        self.zone_centres = zones.copy()
        self._centres[:-1] = zones
        self.model.geom_pos[self._zone_geoms, :2] = zones
        self._set_goal(goal)
        self._prev_goal_distance = prev_distance
        self._labels = dict(labels)
        self._obs[:] = obs
        if rng is not None:
            if self._np_random is None:
                self._np_random = np.random.default_rng()
            self._np_random.bit_generator.state = rng

    # ------------------------------------------------------------------ rendering
    def render(self) -> np.ndarray | None:
        """Top-down HxWx3 uint8 image when ``render_mode == "rgb_array"``."""
        if self.render_mode != "rgb_array":
            return None
        if self._renderer is None:
            self._renderer = mujoco.Renderer(self.model, self.render_height, self.render_width)
            self._renderer.scene.flags[mujoco.mjtRndFlag.mjRND_SHADOW] = False
            self._renderer.scene.flags[mujoco.mjtRndFlag.mjRND_REFLECTION] = False
        mujoco.mj_kinematics(self.model, self.data)   # pick up moved zone / goal geoms
        self._renderer.update_scene(self.data, camera="top")
        return self._renderer.render().copy()

    def close(self) -> None:
        if self._renderer is not None:
            self._renderer.close()
            self._renderer = None
