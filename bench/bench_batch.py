"""Steps per second of the C++ batch of environments (gymnasium.make_vec with the vector entry
point: N closed loops stepped in one call on a thread pool) against one environment
(gym.make, stepped from Python) and gymnasium's AsyncVectorEnv and SyncVectorEnv of the same
N, all of spidar/Hover-v0 (one step = one 100 Hz control tick, 10 physics steps of 1 ms;
autoresets included), measured in one run, interleaved, best of the repeats.

    python3 bench/bench_batch.py [steps=600] [repeats=3] [N ...=2 4]

Prints the rates, the batch's ratio to the single env and to AsyncVectorEnv, the machine's
cores and its load average before and after (other work on the machine lowers every rate).
"""
import os
import sys
import time

import gymnasium as gym
import numpy as np

import spidar.envs  # noqa: F401  (registers the environments)

ENV_ID = "spidar/Hover-v0"


def rate(make, n, steps):
    """Env steps per second over `steps` calls of step(), after a first untimed one (the
    async workers up); `make()` builds the env, `n` envs per call."""
    env = make()
    env.reset(seed=0)
    vector = hasattr(env, "num_envs")
    action = np.zeros((n, 6)) if vector else np.zeros(6)
    step = env.step
    if not vector:  # one env: reset when an episode ends, as a vector env does itself
        def step(a):
            if any(env.step(a)[2:4]):
                env.reset()
    step(action)
    t0 = time.perf_counter()
    for _ in range(steps):
        step(action)
    elapsed = time.perf_counter() - t0
    env.close()
    return n * steps / elapsed


def main():
    steps = int(sys.argv[1]) if len(sys.argv) > 1 else 600
    repeats = int(sys.argv[2]) if len(sys.argv) > 2 else 3
    sizes = [int(a) for a in sys.argv[3:]] or [2, 4]
    load_before = os.getloadavg()
    best = {}
    for _ in range(repeats):  # interleaved: a disturbance hits every variant alike
        best["single"] = max(best.get("single", 0.0), rate(lambda: gym.make(ENV_ID), 1, steps))
        for n in sizes:
            for mode in ("vector_entry_point", "async", "sync"):
                made = rate(lambda: gym.make_vec(ENV_ID, num_envs=n, vectorization_mode=mode), n, steps)
                best[(mode, n)] = max(best.get((mode, n), 0.0), made)
    load_after = os.getloadavg()
    single = best["single"]
    print(f"{ENV_ID}: {steps} steps per env, best of {repeats}; {os.cpu_count()} cores, load average "
          f"{load_before[0]:.2f} before, {load_after[0]:.2f} after")
    print(f"  single env (gym.make)         {single:8.0f} steps/s")
    for n in sizes:
        batch, async_, sync = best[("vector_entry_point", n)], best[("async", n)], best[("sync", n)]
        print(f"  N = {n}: C++ batch {batch:8.0f} steps/s ({batch / single:.2f}x the single env, "
              f"{batch / async_:.2f}x AsyncVectorEnv), AsyncVectorEnv {async_:8.0f} ({async_ / single:.2f}x), "
              f"SyncVectorEnv {sync:8.0f} ({sync / single:.2f}x)")


if __name__ == "__main__":
    main()
