"""The Gymnasium environments: the checker, seeds, action spaces, vector use, learning."""
import importlib.util
from pathlib import Path

import numpy as np
import pytest

gym = pytest.importorskip("gymnasium")
from gymnasium.utils.env_checker import check_env  # noqa: E402

import spidar.envs  # noqa: E402,F401
from spidar.envs import ACTIONS, PAPER_GAINS, SpidarEnv  # noqa: E402

ROOT = Path(__file__).resolve().parents[2]
TASKS = ("Hover", "Track", "Land", "Transform", "Walk")
# Walk's ground control has no flight gains (refused: see the Walk test).
PAIRS = [(task, action) for task in TASKS for action in ACTIONS if (task, action) != ("Walk", "gains")]


@pytest.mark.parametrize("task,action", PAIRS)
def test_every_environment_and_action_space_passes_the_checker(task, action):
    env = gym.make(f"spidar/{task}-v0", action=action)
    check_env(env.unwrapped, skip_render_check=True)
    obs, _ = env.reset(seed=0)
    assert env.observation_space.contains(obs)


def _trajectory(seed, options=None, steps=60):
    env = gym.make("spidar/Hover-v0")
    obs, _ = env.reset(seed=seed, options=options)
    out, rewards = [obs], []
    for k in range(steps):
        obs, reward, *_ = env.step(np.full(6, 0.2 * np.sin(0.1 * k)))
        out.append(obs)
        rewards.append(reward)
    return np.array(out), np.array(rewards)


def test_same_seed_same_trajectory_other_seed_another():
    options = {"mass": 0.05, "com": 0.005, "sensor_noise": True, "rotor_noise": True, "rotor_spread": 0.02,
               "push": 5.0}
    a, ra = _trajectory(3, options)
    b, rb = _trajectory(3, options)
    c, _ = _trajectory(4, options)
    np.testing.assert_array_equal(a, b)
    np.testing.assert_array_equal(ra, rb)
    assert not np.array_equal(a, c)
    plain, _ = _trajectory(3)
    assert not np.array_equal(a, plain)  # the randomisation changes the run
    with pytest.raises(ValueError, match="unknown randomisation option"):
        gym.make("spidar/Hover-v0").reset(seed=0, options={"weight": 1.0})


def test_the_action_spaces_reach_the_robot():
    # Per-rotor thrust: all rotors off and the robot falls; the allocation's hover holds.
    env = SpidarEnv("hover", action="rotors")
    env.reset(seed=0)
    nr = env.model.num_rotors
    fell = False
    for _ in range(100):
        _, reward, terminated, _, info = env.step(np.zeros(3 * nr))
        if terminated:
            fell = True
            break
    assert fell and reward == -10.0
    # A wrench residual pushing up lifts the CoG above its target.
    env = SpidarEnv("hover", action="wrench", target_range=0.0)
    env.reset(seed=0)
    for _ in range(50):
        _, _, _, _, info = env.step(np.array([0.0, 0.0, 0.5, 0.0, 0.0, 0.0]))
    assert info["cog"][2] - info["target"][2] > 0.01
    # Gains: zero position gains let the CoG drift from an offset target; the paper's reach it.
    errors = {}
    for name, gains in (("paper", PAPER_GAINS), ("none", np.where(np.arange(18) < 9, 0.0, PAPER_GAINS))):
        env = SpidarEnv("hover", action="gains", target_range=0.2)
        env.reset(seed=5)
        for _ in range(200):
            _, _, _, _, info = env.step(gains)
        errors[name] = info["position_error"]
    assert errors["paper"] < 0.5 * errors["none"]
    with pytest.raises(ValueError, match="task 'swim'"):
        SpidarEnv("swim")


def test_land_ends_in_a_steady_stance():
    env = gym.make("spidar/Land-v0")
    env.reset(seed=1)
    done, steps = False, 0
    while not done:
        _, _, terminated, truncated, info = env.step(np.zeros(6))
        done, steps = terminated or truncated, steps + 1
    assert terminated and info["landed"] and info["tilt_deg"] < 1.0 and steps < 3000


def test_land_on_drawn_rough_ground_follows_the_seed_and_stands():
    env = gym.make("spidar/Land-v0", randomize={"terrain": 1.0}, render_mode="rgb_array")
    env.reset(seed=3)
    ground = env.unwrapped.loop.scenario.terrain
    assert len(ground.rough) == 1 and ground.rough[0].amplitude == pytest.approx(0.03)
    seed = ground.rough[0].seed
    assert env.render().shape[2] == 3  # drawn on its ground
    done = False
    while not done:
        _, _, terminated, truncated, info = env.step(np.zeros(6))
        done = terminated or truncated
    assert terminated and info["landed"] and info["tilt_deg"] < 5.0
    env.reset()
    assert env.unwrapped.loop.scenario.terrain.rough[0].seed != seed  # each episode its own
    env.reset(seed=3)
    assert env.unwrapped.loop.scenario.terrain.rough[0].seed == seed
    env.reset(options={"terrain": 0.0})
    assert not env.unwrapped.loop.scenario.terrain.rough  # the floor
    with pytest.raises(ValueError, match="terrain"):
        env.reset(options={"terrain": 2.0})


def test_walk_follows_the_gaits_torso_plan_for_one_cycle():
    env = gym.make("spidar/Walk-v0")
    obs, _ = env.reset(seed=0)
    start = obs[:3].copy()
    done, steps, worst, tilt = False, 0, 0.0, 0.0
    while not done:
        obs, reward, terminated, truncated, info = env.step(np.zeros(6))
        done, steps = terminated or truncated, steps + 1
        worst, tilt = max(worst, info["position_error"]), max(tilt, info["tilt_deg"])
        # The observation's offset is the torso plan's, seen by the motion capture.
        np.testing.assert_allclose(obs[-9:-6], info["target"] - info["cog"], atol=1e-3)
    # The cycle ends the episode (truncated: not a fall), before the registered 4000 steps.
    assert truncated and not terminated and steps < 4000
    assert worst < 0.01 and tilt < 1.0 and reward > 0.9
    assert obs[0] - start[0] == pytest.approx(0.2, abs=0.02) and abs(obs[1] - start[1]) < 0.02


def test_walk_refuses_gains_and_its_wrench_residual_reaches_the_ground_allocation():
    with pytest.raises(ValueError, match="no flight gains"):
        gym.make("spidar/Walk-v0", action="gains")
    # A residual pushing up: the rotors take it over from the stance feet.
    load = {}
    for name, action in (("none", np.zeros(6)), ("up", np.array([0.0, 0.0, 1.0, 0.0, 0.0, 0.0]))):
        env = SpidarEnv("walk")
        env.reset(seed=0)
        for _ in range(30):
            env.step(action)
        load[name] = np.asarray(env.loop.log()["contact_force_command"])[-1].reshape(-1, 3)[:, 2].sum()
    assert load["none"] - load["up"] > 0.5 * env.wrench_limit[2]
    # On drawn rough ground it stands the first second of the episode, level.
    env = gym.make("spidar/Walk-v0", randomize={"terrain": 1.0})
    env.reset(seed=2)
    assert len(env.unwrapped.loop.scenario.terrain.rough) == 1
    for _ in range(100):
        _, _, terminated, _, info = env.step(np.zeros(6))
        assert not terminated and info["tilt_deg"] < 2.0


def test_async_vector_env_steps_in_processes():
    envs = gym.vector.AsyncVectorEnv([lambda: gym.make("spidar/Hover-v0", episode_time=0.5)] * 2)
    obs, _ = envs.reset(seed=[1, 2])
    assert obs.shape[0] == 2 and not np.array_equal(obs[0], obs[1])
    for _ in range(60):  # past the 50-step episode: autoreset
        obs, reward, terminated, truncated, _ = envs.step(np.zeros((2, 6)))
    assert np.all(np.isfinite(obs)) and reward.shape == (2,)
    envs.close()


def test_cem_on_the_gains_lowers_the_hover_error():
    spec = importlib.util.spec_from_file_location("cem_gains", ROOT / "examples" / "cem_gains.py")
    cem = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(cem)
    result = cem.cem(iterations=2, population=6, elite=2, seeds=(0,), episode_time=2.0, rng_seed=0)
    assert result["best"] < 0.9 * result["paper"]
    assert result["history"] == sorted(result["history"], reverse=True)
