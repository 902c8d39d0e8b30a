"""sim3d/CityAvoid-v0 (sim3d.envs): gymnasium's own checker, determinism by seed, the law as
the zero-residual policy matching `sim3d sweep` mission for mission, the outcome in the
reward, and a vectorised run in worker processes."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

import sim3d.envs  # noqa: F401  (registers sim3d/CityAvoid-v0)
from sim3d.config.scenario import Scenario
from sim3d.envs.city_avoid import OBSERVATION, OUTCOME_REWARD, CityAvoidEnv
from sim3d.outcome import Outcome
from sim3d.studies.sweep import MissionDraw, SweepPlan, make_settings, mission_seed, run_task


def _episode(env, seed, policy):
    obs, info = env.reset(seed=seed)
    observations, rewards = [obs], []
    while True:
        obs, reward, terminated, truncated, info = env.step(policy(obs, info))
        observations.append(obs)
        rewards.append(reward)
        if terminated or truncated:
            return np.array(observations), np.array(rewards), info


def _zero(obs, info):
    return np.zeros(1, np.float32)


def test_gymnasium_finds_it_and_its_checker_passes():
    from gymnasium.utils.env_checker import check_env

    env = gym.make("sim3d/CityAvoid-v0")
    assert env.observation_space.shape == (len(OBSERVATION),)
    check_env(env.unwrapped, skip_render_check=True)
    again = gym.make("sim3d.envs:sim3d/CityAvoid-v0")  # the module:id form imports it itself
    assert isinstance(again.unwrapped, CityAvoidEnv)


def test_the_same_seed_gives_the_same_episode_bit_for_bit():
    env = CityAvoidEnv()
    rng = np.random.default_rng(0)
    actions = rng.uniform(-0.3, 0.3, size=(400, 1)).astype(np.float32)
    runs = []
    for _ in range(2):
        step = iter(actions)
        runs.append(_episode(env, 11, lambda obs, info, step=step: next(step, np.zeros(1))))
    (obs_a, rew_a, info_a), (obs_b, rew_b, info_b) = runs
    assert np.array_equal(obs_a, obs_b) and np.array_equal(rew_a, rew_b)
    assert info_a["result"] == info_b["result"]
    other = _episode(env, 12, _zero)[0]
    assert not np.array_equal(other[0], obs_a[0])  # another seed: another city and mission


def test_the_zero_residual_is_the_law_and_matches_the_sweep_mission_for_mission():
    """The default law (robust_room) as the reference policy: episode i with seed
    mission_seed(0, i) is sweep run i, same outcome at the same time (the same flight: the
    law's commands, bit for bit)."""
    env = CityAvoidEnv(city="grid_a")
    plan = SweepPlan(
        base=Scenario(city="grid_a"),
        fixed=(),
        params=(),
        settings=make_settings((), ()),
        runs=4,
        root_seed=0,
        draw=MissionDraw(distance_m=600.0),
    )
    outcomes = []
    for task in plan.tasks():
        row = run_task(task)
        assert task.seed == mission_seed(0, task.run)
        _, _, info = _episode(env, task.seed, _zero)
        result = info["result"]
        assert (result["outcome"], result["time_s"]) == (row.outcome, round(row.time_s, 6))
        assert result["path_length_m"] == round(row.path_length_m, 6)
        outcomes.append(row.outcome)
    assert "reached" in outcomes
    # The last episode's whole trajectory is fly()'s, to the bit.
    from sim3d.cities.generate import generate_city
    from sim3d.loop import fly
    from sim3d.studies.mission_draw import drawn_mission

    city = generate_city(task.city_spec, task.seed)
    scenario, _ = drawn_mission(task.scenario, city, task.seed, task.draw)
    flown = fly(scenario, city=city)
    assert np.array_equal(env.flight.pos_ned_m, flown.pos_ned_m)
    assert np.array_equal(env.flight.roll_cmd_rad, flown.roll_cmd_rad)


def test_the_outcome_is_in_the_reward_and_the_episode_ends_there():
    env = CityAvoidEnv(action="roll")
    # Wings level whatever comes (roll 0, no avoidance): straight into a building.
    _, rewards, info = _episode(env, 5, _zero)
    assert info["outcome"] == "collision" and info["time_s"] < 30.0
    assert rewards[-1] <= OUTCOME_REWARD[Outcome.COLLISION] + 5.0
    with pytest.raises(RuntimeError, match="call reset"):
        env.step(np.zeros(1))
    _, rewards, info = _episode(CityAvoidEnv(), mission_seed(0, 0), _zero)
    if info["outcome"] == "reached":
        assert rewards[-1] >= OUTCOME_REWARD[Outcome.REACHED] - 5.0
        assert rewards.sum() > 100.0  # progress over ~600 m plus the goal


def test_bad_options_are_refused_in_one_line():
    with pytest.raises(ValueError, match="decision_hz = 7: expected a divisor"):
        CityAvoidEnv(decision_hz=7)
    with pytest.raises(ValueError, match="action = 'pitch': expected one of residual, roll"):
        CityAvoidEnv(action="pitch")


def test_a_vectorised_run_in_worker_processes():
    envs = gym.make_vec("sim3d/CityAvoid-v0", num_envs=2, vectorization_mode="async")
    try:
        obs, _ = envs.reset(seed=[3, 4])
        assert obs.shape == (2, len(OBSERVATION)) and not np.array_equal(obs[0], obs[1])
        for _ in range(5):
            obs, reward, *_ = envs.step(np.zeros((2, 1), np.float32))
        assert obs.shape == (2, len(OBSERVATION)) and reward.shape == (2,)
    finally:
        envs.close()
