"""Gymnasium's and SB3's conventions: render_mode, the registered max_episode_steps, make_vec's
vector entry point (the C++ batch) giving each env exactly the single env's episodes across
autoresets, bad input refused with a message; SB3's check_env, make_vec_env and the PPO
example (skipped without stable-baselines3). Episodes of a few steps."""
import importlib.util
from pathlib import Path

import numpy as np
import pytest

gym = pytest.importorskip("gymnasium")
AutoresetMode = pytest.importorskip("gymnasium.vector").AutoresetMode

import spidar.envs  # noqa: E402,F401
from spidar import _core  # noqa: E402
from spidar.envs import SpidarEnv  # noqa: E402
from spidar.envs_vector import SpidarVectorEnv  # noqa: E402
from spidar.missions import Hover  # noqa: E402

ROOT = Path(__file__).resolve().parents[2]
# 5 steps per episode, every draw of the randomisation in play.
SHORT = {"episode_time": 0.05, "randomize": {"push": 20.0, "sensor_noise": True, "mass": 0.02}}


def _actions(k, n):
    return np.array([[0.6 * np.sin(0.7 * k + 1.3 * i + j) for j in range(6)] for i in range(n)])


def test_render_modes_and_the_registered_episode_length():
    assert gym.spec("spidar/Hover-v0").max_episode_steps == 500
    assert gym.spec("spidar/Land-v0").max_episode_steps == 3000
    env = gym.make("spidar/Hover-v0", render_mode=None)
    env.reset(seed=0)
    assert env.render() is None
    env = gym.make("spidar/Hover-v0", render_mode="rgb_array")
    env.reset(seed=0)
    image = env.render()
    assert image.dtype == np.uint8 and image.ndim == 3 and image.shape[2] == 3
    assert len(np.unique(image.reshape(-1, 3), axis=0)) > 10  # a drawing, not a blank
    with pytest.raises(ValueError, match="render_mode 'human'"):
        SpidarEnv(render_mode="human")  # gym.make wraps the rgb_array frames in its HumanRendering
    # The registered limit truncates through gym.make's TimeLimit; the env's own at episode_time.
    env = gym.make("spidar/Hover-v0", episode_time=10.0, max_episode_steps=3)
    env.reset(seed=0)
    flags = [env.step(np.zeros(6))[3] for _ in range(3)]
    assert flags == [False, False, True]


def test_the_task_env_matches_the_closed_loop_stepped_by_hand():
    # An independent check of the C++ task: the loop's step_env and the reward written here.
    env = SpidarEnv("hover", episode_time=0.3, target_range=0.0)
    obs, info = env.reset(seed=4)
    sc = env.scenario
    sc.duration = 0.3
    lp = _core.ClosedLoop(env.model, sc, [Hover(duration=1.3)])
    target = np.concatenate([lp.cog_target.position, np.zeros(3)])
    ref, _, _ = lp.step_env("none", np.zeros(0), 0, target)
    np.testing.assert_array_equal(obs, np.concatenate([ref, np.zeros(6)]))
    for k in range(30):
        a = _actions(k, 1)[0]
        obs, reward, terminated, truncated, info = env.step(a)
        ref, truth, _ = lp.step_env("wrench", a * env.wrench_limit, 1, target)
        np.testing.assert_array_equal(obs, np.clip(np.concatenate([ref, a]), env.observation_space.low,
                                                   env.observation_space.high))
        error = np.linalg.norm(truth[0:3] - truth[3:6])
        np.testing.assert_allclose(reward, np.exp(-error / 0.05) - 0.01 * a @ a, rtol=1e-12)
        assert not terminated and truncated == (k == 29)
    # The episode's loop is rebuilt in place: a reference to it follows the next episode.
    loop = env.loop
    assert loop.ticks == 30
    env.reset()
    assert loop.ticks == 0 and env.loop.ticks == 0


def _single_run(n, seed, steps, mode, **kwargs):
    """What n single envs give for `steps` vector steps: obs, rewards, ends and (same step)
    final observations, as the vector API would report them."""
    envs = [SpidarEnv(**kwargs) for _ in range(n)]
    obs = [e.reset(seed=seed + i)[0] for i, e in enumerate(envs)]
    ended = [False] * n
    out = []
    for k in range(steps):
        row = {"obs": [], "reward": [], "done": [], "final": [None] * n}
        for i, e in enumerate(envs):
            if mode == AutoresetMode.NEXT_STEP and ended[i]:
                o, r, d = e.reset()[0], 0.0, False
            else:
                o, r, te, tr, _ = e.step(_actions(k, n)[i])
                d = te or tr
                if mode == AutoresetMode.SAME_STEP and d:
                    row["final"][i] = o
                    o = e.reset()[0]
            ended[i] = d
            row["obs"].append(o)
            row["reward"].append(r)
            row["done"].append(d)
        out.append(row)
    return obs, out


@pytest.mark.parametrize("mode", [AutoresetMode.NEXT_STEP, AutoresetMode.SAME_STEP])
def test_make_vec_is_the_c_plus_plus_batch_and_each_env_the_single_one(mode):
    n, steps = 3, 12
    kwargs = {"autoreset_mode": mode} if mode != AutoresetMode.NEXT_STEP else {}
    envs = gym.make_vec("spidar/Hover-v0", num_envs=n, vectorization_mode="vector_entry_point", **SHORT, **kwargs)
    assert isinstance(envs.unwrapped, SpidarVectorEnv) and envs.metadata["autoreset_mode"] == mode
    assert 1 <= envs.unwrapped.threads <= n
    first, expected = _single_run(n, 10, steps, mode, **SHORT)
    obs, info = envs.reset(seed=10)
    np.testing.assert_array_equal(obs, np.array(first))
    assert info["_cog"].all() and info["cog"].shape == (n, 3)
    seen_reset = False
    for k in range(steps):
        obs, reward, terminated, truncated, info = envs.step(_actions(k, n))
        row = expected[k]
        np.testing.assert_array_equal(obs, np.array(row["obs"]), err_msg=f"step {k}")
        np.testing.assert_array_equal(reward, np.array(row["reward"]), err_msg=f"step {k}")
        np.testing.assert_array_equal(terminated | truncated, np.array(row["done"]))
        for i, final in enumerate(row["final"]):
            if final is not None:
                seen_reset = True
                assert info["_final_obs"][i] and info["final_info"]["_position_error"][i]
                np.testing.assert_array_equal(info["final_obs"][i], final)
        if mode == AutoresetMode.NEXT_STEP and k > 0 and any(expected[k - 1]["done"]):
            seen_reset = True
            was = np.array(expected[k - 1]["done"])
            stepped = info.get("_position_error", np.zeros(n, bool))
            assert not stepped[was].any() and stepped[~was].all()
    assert seen_reset  # the 5-step episodes ended and restarted within the run
    envs.close()


INFO_KEYS = ("cog", "target", "position_error", "tilt_deg", "landed", "error")


def _check_info(info, i, expected, where):
    """Env i's entries of a vector info are exactly the single env's info `expected`."""
    for key in INFO_KEYS:
        has = bool(info.get(f"_{key}", np.zeros(i + 1, bool))[i])
        assert has == (key in expected), f"{where}: {key}"
        if has:
            np.testing.assert_array_equal(info[key][i], expected[key], err_msg=f"{where}: {key}")


@pytest.mark.parametrize("mode", [AutoresetMode.NEXT_STEP, AutoresetMode.SAME_STEP])
def test_the_vector_info_is_each_single_envs_info(mode):
    # Land's episodes of 5 steps: their ends report landed; pushes make the envs differ.
    n, steps = 2, 12
    kwargs = {"task": "land", "episode_time": 0.05, "randomize": {"push": 20.0, "sensor_noise": True}}
    envs = SpidarVectorEnv(n, autoreset_mode=mode, **kwargs)
    singles = [SpidarEnv(**kwargs) for _ in range(n)]
    envs.reset(seed=5)
    for i, e in enumerate(singles):
        e.reset(seed=5 + i)
    ended = [False] * n
    finals = 0
    for k in range(steps):
        actions = _actions(k, n)
        *_, info = envs.step(actions)
        for i, e in enumerate(singles):
            if ended[i]:  # next step: this step is the reset
                expected, ended[i] = e.reset()[1], False
            else:
                *_, terminated, truncated, expected = e.step(actions[i])
                ended[i] = terminated or truncated
            if mode == AutoresetMode.SAME_STEP and ended[i]:
                assert info["_final_info"][i] and "landed" in expected
                _check_info(info["final_info"], i, expected, f"step {k}, env {i}, final_info")
                expected, ended[i] = e.reset()[1], False
                finals += 1
            _check_info(info, i, expected, f"step {k}, env {i}")
    assert finals == (2 * n if mode == AutoresetMode.SAME_STEP else 0)


def test_bad_input_gets_a_message_naming_it():
    with pytest.raises(ValueError, match="num_envs = 0"):
        gym.make_vec("spidar/Hover-v0", num_envs=0, vectorization_mode="vector_entry_point")
    with pytest.raises(ValueError, match="task 'swim'"):
        SpidarVectorEnv(2, task="swim")
    with pytest.raises(ValueError, match="episode_time"):
        SpidarVectorEnv(2, episode_time=-1.0)
    with pytest.raises(ValueError, match="threads = -1"):
        SpidarVectorEnv(2, threads=-1)
    with pytest.raises(ValueError, match="randomize.push"):
        SpidarVectorEnv(2, randomize={"push": float("nan")})
    envs = SpidarVectorEnv(2, **SHORT)
    with pytest.raises(ValueError, match="no episode running"):
        envs.step(np.zeros((2, 6)))
    envs.reset(seed=0)
    bad = np.zeros((2, 6))
    bad[1, 3] = np.nan
    with pytest.raises(ValueError, match=r"actions\[1, 3\] = nan is not finite"):
        envs.step(bad)
    with pytest.raises(ValueError, match=r"shape \(6,\)"):
        envs.step(np.zeros(6))
    with pytest.raises(ValueError, match="3 seeds for num_envs = 2"):
        envs.reset(seed=[1, 2, 3])
    with pytest.raises(ValueError, match="reset_mask"):
        envs.reset(options={"reset_mask": np.array([1, 0])})
    with pytest.raises(ValueError, match="unknown randomisation option"):
        envs.reset(options={"weight": 1.0})
    obs, *_ = envs.step(np.zeros((2, 6)))  # the refused calls moved nothing
    assert np.all(np.isfinite(obs))
    env = gym.make("spidar/Hover-v0")
    env.reset(seed=0)
    with pytest.raises(ValueError, match="non-finite"):
        env.step(np.array([0.0, np.inf, 0.0, 0.0, 0.0, 0.0]))
    with pytest.raises(ValueError, match="shape"):
        env.unwrapped.step(np.zeros(5))
    with pytest.raises(ValueError, match="seed"):
        _core.TaskEnv(env.unwrapped.model, env.unwrapped.scenario, _core.EnvSettings()).seed(-1)


def test_disabled_autoreset_needs_a_reset_mask():
    envs = SpidarVectorEnv(2, autoreset_mode=AutoresetMode.DISABLED, **SHORT)
    envs.reset(seed=3)
    for _ in range(5):
        *_, terminated, truncated, _ = envs.step(np.zeros((2, 6)))
    assert (terminated | truncated).all()
    with pytest.raises(ValueError, match="autoreset is disabled"):
        envs.step(np.zeros((2, 6)))
    obs, info = envs.reset(options={"reset_mask": np.array([True, False])})
    assert info["_cog"].tolist() == [True, False]
    with pytest.raises(ValueError, match="env 1"):
        envs.step(np.zeros((2, 6)))
    envs.reset(options={"reset_mask": np.array([False, True])})
    envs.step(np.zeros((2, 6)))
    frames = SpidarVectorEnv(2, render_mode="rgb_array", **SHORT)
    frames.reset(seed=0)
    images = frames.render()
    assert len(images) == 2 and images[0].shape == images[1].shape and images[0].dtype == np.uint8


def test_stable_baselines3_checker_make_vec_env_and_ppo_example():
    pytest.importorskip("stable_baselines3")
    from stable_baselines3.common.env_checker import check_env
    from stable_baselines3.common.env_util import make_vec_env

    check_env(gym.make("spidar/Hover-v0").unwrapped)
    vec = make_vec_env("spidar/Hover-v0", n_envs=2, seed=0, env_kwargs={"episode_time": 0.1})
    obs = vec.reset()
    assert obs.shape == (2, 54)
    for _ in range(12):  # past the 10-step episodes: SB3's own autoreset
        obs, reward, done, infos = vec.step(np.zeros((2, 6)))
    assert np.all(np.isfinite(obs)) and reward.shape == (2,)
    vec.close()
    spec = importlib.util.spec_from_file_location("ppo_hover", ROOT / "examples" / "ppo_hover.py")
    ppo = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(ppo)
    result = ppo.train(timesteps=256, episodes=1, episode_time=0.2, n_steps=64, seed=0)
    assert result["timesteps"] >= 256
    assert np.isfinite(result["before"]) and np.isfinite(result["after"])
