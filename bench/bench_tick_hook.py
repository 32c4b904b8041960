"""The price of the per-tick Python path: the same hover run without a hook, with a hook that
does nothing, and with a hook that computes a small PD on the thrust in NumPy. Ratios against
the run without a hook, measured here (median of 5 interleaved repetitions).

    python3 bench/bench_tick_hook.py [duration_s] [control_rate_hz]
"""
import statistics
import sys
import time

import numpy as np

import spidar
from spidar import experiments


def main():
    duration = float(sys.argv[1]) if len(sys.argv) > 1 else 20.0
    rate = float(sys.argv[2]) if len(sys.argv) > 2 else 100.0
    model = spidar.load_model()
    z_ref = {"z": None}

    def nothing(tick):
        pass

    def numpy_pd(tick):
        # A toy altitude correction on top of the built-in commands: reads sensors, writes thrust.
        z = tick.sensors.base_position[2]
        if z_ref["z"] is None:
            z_ref["z"] = z
        tick.thrust = tick.thrust * (1.0 + 0.01 * np.clip(z_ref["z"] - z, -1.0, 1.0))

    cases = {"no hook": None, "empty hook": nothing, "NumPy hook": numpy_pd}
    times = {name: [] for name in cases}
    for _ in range(5):
        for name, hook in cases.items():
            lp = experiments.loop("hover", model=model, on_tick=hook, duration=duration, control_rate=rate)
            t0 = time.perf_counter()
            lp.run()
            times[name].append(time.perf_counter() - t0)
    base = statistics.median(times["no hook"])
    ticks = duration * rate
    print(f"hover, {duration:g} s simulated, control {rate:g} Hz ({ticks:.0f} ticks), median of 5")
    for name, values in times.items():
        t = statistics.median(values)
        print(f"  {name:11s} {t:7.3f} s  {1e6 * (t - base) / ticks:+7.1f} us/tick  ratio {t / base:5.2f}")


if __name__ == "__main__":
    main()
