"""Deep RL on the wrench residual: Stable-Baselines3's PPO learns a residual on the desired
wrench of eq 15 for spidar/Hover-v0 (the built-in controller and allocation stay in the loop),
and the mean episode return before and after a short training is printed.

    python3 examples/ppo_hover.py [timesteps=10000]

Needs stable-baselines3 and torch (a CPU build is enough: pip install stable-baselines3 torch).
The returns are those of the policy as it acts while it learns (actions drawn from it), on the
same evaluation episodes (fixed seeds) before and after; the untrained policy's random
residuals cost reward, which training removes. Trains on SB3's make_vec_env (two envs).
"""
import sys
import time

import gymnasium as gym
import numpy as np

import spidar.envs  # noqa: F401  (registers the environments)

ENV_ID = "spidar/Hover-v0"


def evaluate(model, env, episodes, seed=1000):
    """Mean return over `episodes` episodes (seeds seed, seed + 1, ...), actions drawn from the policy."""
    returns = []
    for e in range(episodes):
        obs, _ = env.reset(seed=seed + e)
        total, done = 0.0, False
        while not done:
            action, _ = model.predict(obs, deterministic=False)
            obs, reward, terminated, truncated, _ = env.step(action)
            total += reward
            done = terminated or truncated
        returns.append(total)
    return float(np.mean(returns))


def train(timesteps=10000, episodes=5, episode_time=1.0, n_steps=256, seed=0):
    """Returns {"before", "after": mean evaluation returns, "timesteps": trained, "seconds"}."""
    import torch
    from stable_baselines3 import PPO
    from stable_baselines3.common.env_util import make_vec_env

    torch.set_num_threads(1)  # a small MLP: threads only wait for each other
    t0 = time.perf_counter()
    kwargs = {"episode_time": episode_time, "target_range": 0.0}
    vec = make_vec_env(ENV_ID, n_envs=2, seed=seed, env_kwargs=kwargs)
    model = PPO("MlpPolicy", vec, n_steps=n_steps, batch_size=64, seed=seed, device="cpu", verbose=0)
    eval_env = gym.make(ENV_ID, **kwargs)
    before = evaluate(model, eval_env, episodes)
    model.learn(total_timesteps=timesteps)
    after = evaluate(model, eval_env, episodes)
    vec.close()
    eval_env.close()
    return {"before": before, "after": after, "timesteps": int(model.num_timesteps),
            "seconds": time.perf_counter() - t0}


def main():
    timesteps = int(sys.argv[1]) if len(sys.argv) > 1 else 10000
    r = train(timesteps)
    print(f"PPO on {ENV_ID}, {r['timesteps']} steps in {r['seconds']:.0f} s: mean return "
          f"before {r['before']:.2f} -> after {r['after']:.2f} (at most 100 per 1 s episode)")


if __name__ == "__main__":
    main()
