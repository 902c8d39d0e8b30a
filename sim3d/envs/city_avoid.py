"""`sim3d/CityAvoid-v0`: one mission in an unseen city per episode, as `sim3d sweep` draws them.

The same closed loop as `sim3d fly` (JSBSim, the two rangefinders, the guidance law's filters
and transform), stepped by a policy (`sim3d.loop.open_loop`): the law still runs every tick,
so its filtered signals are the observation and its command is there to follow, correct or
ignore. docs/envs.md describes the spaces, the reward and the reference policies.

Episodes: `reset(seed=S)` flies the mission a sweep's run with city seed S flies (its city,
start, goal and heading; `sim3d.studies.sweep.mission_seed(root, run)` gives a sweep's S), bit
for bit the same for the same S; `reset()` without a seed draws S from the env's generator.
"""

from __future__ import annotations

import contextlib
import math
from pathlib import Path
from typing import Any, ClassVar

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from sim3d.cities.generate import generate_city
from sim3d.cities.registry import resolve_city_spec
from sim3d.config.scenario import Scenario, override
from sim3d.loop import open_loop
from sim3d.outcome import Outcome
from sim3d.studies.mission_draw import MissionDraw, drawn_mission

# The observation, in order (float32): what the flight software sees after a tick.
OBSERVATION = (
    "left_range_m",  # filtered range along the left beam (max range: no obstacle)
    "right_range_m",
    "left_horizontal_m",  # eq. 4's horizontal distance to the left hit (max range: none)
    "right_horizontal_m",
    "left_approach_mps",  # rate of approach of the left obstacle, negative closing (0: none)
    "right_approach_mps",
    "heading_error_rad",  # bearing of the active waypoint minus heading, in [-pi, pi]
    "roll_rad",  # positive right wing down
    "airspeed_mps",
    "height_agl_m",
    "law_roll_cmd_rad",  # the guidance law's own command this tick
)
_APPROACH_LIMIT_MPS = 50.0
_MAX_HEIGHT_M = 3_100.0
ACTIONS = ("residual", "roll")
# Reward weights (docs/envs.md): progress toward the goal, a clearance penalty near
# obstacles, and the outcome at the end.
PROGRESS_PER_M = 0.1
CLEARANCE_PENALTY = 0.1  # per tick, scaled from 0 at `NEAR_M` to 1 at contact
NEAR_M = 10.0
OUTCOME_REWARD = {
    Outcome.REACHED: 100.0,
    Outcome.COLLISION: -100.0,
    Outcome.GROUND: -100.0,
    Outcome.DIVERGED: -100.0,
}


class CityAvoidEnv(gym.Env):
    """One mission in an unseen city of `city`'s family per episode.

    action "residual" (default): a roll added to the law's own command, as a fraction of the
    bank limit (a zero action flies the law exactly); "roll": the roll command itself, as a
    fraction of the bank limit. `decision_hz` (a divisor of the control rate, 50 Hz): the
    action is held for 50 / decision_hz ticks. `controller_preset` names the law (default:
    robust_room, the simulator's); `scenario` may set anything else (wind, faults, sensors).
    `record_dir`: a Rerun recording per episode, `episode-S.rrd`.
    """

    metadata: ClassVar[dict] = {"render_modes": []}

    def __init__(
        self,
        city: str = "grid_a",
        controller_preset: str | None = None,
        distance_m: float = 600.0,
        decision_hz: float = 10.0,
        action: str = "residual",
        scenario: Scenario | None = None,
        record_dir: str | Path | None = None,
    ) -> None:
        if action not in ACTIONS:
            raise ValueError(f"action = {action!r}: expected one of {', '.join(ACTIONS)}")
        base = scenario if scenario is not None else Scenario()
        base = override(base, "city", city, "CityAvoidEnv")
        if controller_preset is not None:
            base = override(base, "controller_preset", controller_preset, "CityAvoidEnv")
        control_hz = base.rates.control_hz
        ticks = control_hz / decision_hz if decision_hz > 0 else math.nan
        if not (ticks >= 1 and abs(ticks - round(ticks)) < 1e-9):
            raise ValueError(
                f"decision_hz = {decision_hz!r}: expected a divisor of the control rate "
                f"({control_hz:g} Hz), e.g. 10"
            )
        self.ticks_per_step = round(ticks)
        self.action_mode = action
        self._base = base
        self._spec, _ = resolve_city_spec(base.city)
        self._draw = MissionDraw(distance_m=distance_m)
        self._record_dir = Path(record_dir) if record_dir is not None else None
        self._max_range_m = float(base.sensor.max_range_m)
        r, v, h = self._max_range_m, _APPROACH_LIMIT_MPS, math.pi / 2
        low = [0, 0, 0, 0, -v, -v, -math.pi, -h, 0, 0, -h]
        high = [r, r, r, r, v, v, math.pi, h, 80.0, _MAX_HEIGHT_M, h]
        self.observation_space = spaces.Box(
            np.array(low, np.float32), np.array(high, np.float32), dtype=np.float32
        )
        self.action_space = spaces.Box(-1.0, 1.0, shape=(1,), dtype=np.float32)
        self._episode = contextlib.ExitStack()
        self._loop = None
        self.flight = None  # the last finished episode's sim3d.outcome.Flight

    # --- gymnasium API -----------------------------------------------------------------------

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None):
        super().reset(seed=seed)
        self._episode.close()
        episode_seed = seed if seed is not None else int(self.np_random.integers(0, 2**32))
        city = generate_city(self._spec, episode_seed)
        scenario, where = drawn_mission(self._base, city, episode_seed, self._draw)
        recorder = None
        if self._record_dir is not None:
            from sim3d.output.rerun_recorder import RerunRecorder

            path = self._record_dir / f"episode-{episode_seed}.rrd"
            recorder = RerunRecorder(path=path, recording_name=f"{city.name} seed {episode_seed}")
            self._episode.callback(recorder.close)
        self._loop = self._episode.enter_context(open_loop(scenario, recorder, city))
        self._bank_limit_rad = float(self._loop.law.config.bank_limit_rad)
        self._law_roll_rad = 0.0  # no tick yet: the flight starts with wings level
        self._out = None
        self._last_goal_m = self._loop.goal_distance_m
        self.flight = None
        info = {"seed": episode_seed, **where}
        return self._observation(), info

    def step(self, action):
        loop = self._loop
        if loop is None or loop.ended or self.flight is not None:
            raise RuntimeError("step() after the episode ended: call reset()")
        a = float(np.clip(np.asarray(action, dtype=float).reshape(-1)[0], -1.0, 1.0))
        reward = 0.0
        for _ in range(self.ticks_per_step):
            roll = a * self._bank_limit_rad
            if self.action_mode == "residual":
                roll = self._law_roll_rad + roll if a != 0.0 else self._law_roll_rad
            if self._out is None:
                loop.fdm.command(roll_rad=roll)  # before the first tick: nothing to log
            else:
                loop.apply(roll)
            self._out = loop.tick()
            if self._out is not None:
                self._law_roll_rad = self._out.roll_cmd_rad
                reward += self._tick_reward()
            if loop.ended or loop.time_up:
                break
        terminated = loop.ended
        truncated = not terminated and loop.time_up
        if terminated or truncated:
            self.flight = loop.finish()
            reward += OUTCOME_REWARD.get(loop.outcome, 0.0)
        observation = self._observation()
        self._episode_end_cleanup(terminated or truncated)
        return observation, reward, terminated, truncated, self._info(loop)

    def close(self) -> None:
        self._episode.close()
        self._loop = None

    # --- internals ---------------------------------------------------------------------------

    def _tick_reward(self) -> float:
        loop = self._loop
        goal_m = loop.goal_distance_m
        reward = PROGRESS_PER_M * (self._last_goal_m - goal_m)
        self._last_goal_m = goal_m
        clearance = loop.clearance_m
        if clearance < NEAR_M:
            reward -= CLEARANCE_PENALTY * (1.0 - max(clearance, 0.0) / NEAR_M)
        return reward

    def _observation(self) -> np.ndarray:
        loop, out, r = self._loop, self._out, self._max_range_m
        state = loop.state
        waypoints = loop.mission.waypoints_ne_m
        index = min(out.waypoint_index if out is not None else 0, len(waypoints) - 1)
        dn, de = waypoints[index] - state.pos_ned_m[:2]
        heading_error = math.remainder(math.atan2(de, dn) - state.yaw_rad, 2.0 * math.pi)
        if out is None:
            beams = [r, r, r, r, 0.0, 0.0]
        else:
            left, right = out.left, out.right
            beams = [
                left.filtered_range_m, right.filtered_range_m,
                left.obstacle_m, right.obstacle_m,
                left.approach_rate_mps, right.approach_rate_mps,
            ]  # fmt: skip
        values = [
            *beams, heading_error, state.roll_rad, state.airspeed_mps, state.height_agl_m,
            self._law_roll_rad,
        ]  # fmt: skip
        obs = np.array(values, dtype=np.float64)
        obs[:4] = np.where(np.isfinite(obs[:4]), obs[:4], r)  # inf: no obstacle in range
        obs = np.nan_to_num(obs, nan=0.0)
        low, high = self.observation_space.low, self.observation_space.high
        return np.clip(obs, low, high).astype(np.float32)

    def _info(self, loop) -> dict[str, Any]:
        info = {
            "time_s": float(loop.state.time_s),
            "goal_distance_m": float(loop.goal_distance_m),
            "clearance_m": float(getattr(loop, "clearance_m", math.inf)),
            "law_roll_cmd_rad": float(self._law_roll_rad),
            "outcome": loop.outcome.value if loop.ended or self.flight is not None else None,
        }
        if self._out is not None:
            info["mode"] = self._out.mode.name.lower()
            info["waypoint_index"] = int(self._out.waypoint_index)
        if self.flight is not None:
            info["result"] = self.flight.result.to_json_dict()
        return info

    def _episode_end_cleanup(self, done: bool) -> None:
        if done:  # free the world and the flight model now, not at the next reset
            loop = self._loop
            self._episode.close()
            self._loop = _Ended(loop)


class _Ended:
    """What a finished episode's loop still answers (state, outcome) once its world is freed."""

    def __init__(self, loop) -> None:
        self.state, self.outcome, self.mission = loop.state, loop.outcome, loop.mission
        self.ended, self.time_up = True, loop.time_up
        self.goal_distance_m = loop.goal_distance_m
        self.clearance_m = getattr(loop, "clearance_m", math.inf)
