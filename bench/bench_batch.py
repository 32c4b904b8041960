"""Steps per second of the C++ batch of environments (gymnasium.make_vec with the vector entry
point: N closed loops stepped in one call on a thread pool) against one environment
(gym.make, stepped from Python) and gymnasium's AsyncVectorEnv and SyncVectorEnv of the same
N, all of spidar/Hover-v0 (one step = one 100 Hz control tick, 10 physics steps of 1 ms;
autoresets included), measured in one run, interleaved, best of the repeats.

    python3 bench/bench_batch.py [steps=600] [repeats=3] [N ...=2 4]

The ceiling: what the machine gives two independent processes, each stepping one env as the
single env does, started together, against one such process alone (no batch can beat it: it
shares nothing but the hardware). The batch with one thread beside its pool's shows what the
pool adds over stepping the N envs one after the other.

Prints the rates, the batch's ratios to the single env, to AsyncVectorEnv and to the ceiling,
the machine's cores and its load average before and after (other work lowers every rate).
"""
import multiprocessing
import os
import sys
import time

import gymnasium as gym
import numpy as np

import spidar.envs  # noqa: F401  (registers the environments)

ENV_ID = "spidar/Hover-v0"


def stepper(make, n):
    """A function of one step of the env `make()` builds (reset when an episode of a single
    env ends, as a vector env does itself), after a first untimed step (async workers up)."""
    env = make()
    env.reset(seed=0)
    vector = hasattr(env, "num_envs")
    action = np.zeros((n, 6)) if vector else np.zeros(6)
    step = env.step
    if not vector:
        def step(a):
            if any(env.step(a)[2:4]):
                env.reset()
    step(action)
    return env, lambda: step(action)


def rate(make, n, steps):
    """Env steps per second over `steps` calls of step(); `n` envs per call."""
    env, step = stepper(make, n)
    t0 = time.perf_counter()
    for _ in range(steps):
        step()
    elapsed = time.perf_counter() - t0
    env.close()
    return n * steps / elapsed


def ceiling_worker(conn):
    """A process stepping one env when told: receives a number of steps, sends back its
    (start, end) on the monotonic clock every process shares; None stops it."""
    env, step = stepper(lambda: gym.make(ENV_ID), 1)
    conn.send("ready")
    while (steps := conn.recv()) is not None:
        t0 = time.monotonic()
        for _ in range(steps):
            step()
        conn.send((t0, time.monotonic()))
    env.close()


def processes_rate(conns, steps):
    """Steps per second of the workers of `conns` started together: all their steps over the
    time from the first start to the last end."""
    for conn in conns:
        conn.send(steps)
    spans = [conn.recv() for conn in conns]
    return len(conns) * steps / (max(e for _, e in spans) - min(s for s, _ in spans))


def main():
    steps = int(sys.argv[1]) if len(sys.argv) > 1 else 600
    repeats = int(sys.argv[2]) if len(sys.argv) > 2 else 3
    sizes = [int(a) for a in sys.argv[3:]] or [2, 4]
    spawn = multiprocessing.get_context("spawn")  # fresh interpreters: no threads inherited
    pipes = [spawn.Pipe() for _ in range(2)]
    workers = [spawn.Process(target=ceiling_worker, args=(child,), daemon=True) for _, child in pipes]
    for w in workers:
        w.start()
    conns = [parent for parent, _ in pipes]
    for conn in conns:
        assert conn.recv() == "ready"
    load_before = os.getloadavg()
    best = {}

    def keep(key, value):
        best[key] = max(best.get(key, 0.0), value)

    for _ in range(repeats):  # interleaved: a disturbance hits every variant alike
        keep("single", rate(lambda: gym.make(ENV_ID), 1, steps))
        keep("one process", processes_rate(conns[:1], steps))
        keep("two processes", processes_rate(conns, steps))
        for n in sizes:
            for mode in ("vector_entry_point", "async", "sync"):
                keep((mode, n), rate(lambda: gym.make_vec(ENV_ID, num_envs=n, vectorization_mode=mode), n, steps))
            one_thread = {"vectorization_mode": "vector_entry_point", "threads": 1}
            keep(("one thread", n), rate(lambda: gym.make_vec(ENV_ID, num_envs=n, **one_thread), n, steps))
    load_after = os.getloadavg()
    for conn, w in zip(conns, workers):
        conn.send(None)
        w.join()
    single = best["single"]
    ceiling = best["two processes"] / best["one process"]
    print(f"{ENV_ID}: {steps} steps per env, best of {repeats}; {os.cpu_count()} cores, load average "
          f"{load_before[0]:.2f} before, {load_after[0]:.2f} after")
    print(f"  single env (gym.make)         {single:8.0f} steps/s")
    print(f"  ceiling: 2 processes of one env each {best['two processes']:8.0f} steps/s in all, "
          f"one alone {best['one process']:8.0f}: {ceiling:.2f}x")
    for n in sizes:
        batch, async_, sync = best[("vector_entry_point", n)], best[("async", n)], best[("sync", n)]
        alone = best[("one thread", n)]
        print(f"  N = {n}: C++ batch {batch:8.0f} steps/s ({batch / single:.2f}x the single env, "
              f"{batch / async_:.2f}x AsyncVectorEnv, {batch / alone:.2f}x the batch on one thread {alone:.0f}), "
              f"AsyncVectorEnv {async_:8.0f} ({async_ / single:.2f}x), "
              f"SyncVectorEnv {sync:8.0f} ({sync / single:.2f}x)")
    print(f"  the batch of N = {sizes[0]} against the ceiling: {best[('vector_entry_point', sizes[0])] / single:.2f}x "
          f"the single env of a possible {ceiling:.2f}x")


if __name__ == "__main__":
    main()
