"""Cost of walking on a heightfield against walking on the plane, in one process: the walk
preset's creeping gait (same settings, same seed) on the plane z = 0, and on a flat
heightfield at z = 0 in its place (plane off) and on rough ground of +-1 cm under the robot:

    python3 bench/bench_terrain.py [cycles=1] [repeats=3] [resolution_m=0.02]

Prints the best wall time of each over the repeats (interleaved, the least disturbed by a
shared machine) and its ratio to the plane (the target is at most 1.3 for the heightfield).
"""
import sys
import time

import numpy as np

from spidar import _core, config, load_model
from spidar import terrain as T


def grounds(resolution):
    n = int(round(4.0 / resolution)) + 1           # 4 m x 4 m around the robot
    flat = _core.Terrain(plane=False, heightfields=[T.heightfield(np.zeros((n, n)), resolution)])
    rough = _core.Terrain(rough=[_core.TerrainRough(length=4.0, width=4.0, amplitude=0.01, wavelength=0.3,
                                                    resolution=resolution, seed=1, border=0.3)])
    return {"plane": None, "flat heightfield": flat, "rough +-1 cm": rough}


def timed(model, cycles, terrain):
    cfg = config.resolve("walk", overrides={"gait.cycles": cycles, "settle_time": 1.0})
    sc = cfg.build()
    if terrain is not None:
        sc.terrain = terrain
    loop = _core.ClosedLoop(model, sc, cfg.plan().phases())
    t0 = time.perf_counter()
    loop.run()
    return time.perf_counter() - t0, loop.time, int(np.asarray(loop.log()["gait_cycle"]).max())


def main():
    cycles = int(sys.argv[1]) if len(sys.argv) > 1 else 1
    repeats = int(sys.argv[2]) if len(sys.argv) > 2 else 3
    resolution = float(sys.argv[3]) if len(sys.argv) > 3 else 0.02
    model = load_model()
    ways = grounds(resolution)
    times = {name: [] for name in ways}
    info = {}
    for _ in range(repeats):
        for name, terrain in ways.items():
            seconds, sim_time, done = timed(model, cycles, terrain)
            times[name].append(seconds)
            info[name] = (sim_time, done)
    base = min(times["plane"])
    print(f"walk preset, {cycles} cycle(s), heightfield spacing {resolution} m, best of {repeats}")
    for name, values in times.items():
        best = min(values)
        sim_time, done = info[name]
        print(f"  {name:<18} {best:7.3f} s wall  {sim_time:6.2f} s simulated  cycles {done}  "
              f"ratio {best / base:5.3f}")


if __name__ == "__main__":
    main()
