"""Wall time of the closed loop with the hardware profile against the ideal closed loop,
measured in the same process, alternating, best of R repeats. A benchmark, not a test.

The ideal runs are the scenario's presets as they are, once at the preset's control rate
(100 Hz) and once at the profile's 40 Hz (the same controller work as the hardware run, so the
ratio is the cost of the simulated hardware alone).

Also timed: the hardware world with the authors' controller (profile `authors` on top), and
world 0 drawn from the priors (hardware_validation.draw_world) with it.

Usage: python bench/bench_hardware.py [--scenario NAME] [--duration S] [--repeats R]
"""
import argparse
import time

from spidar import _core, experiments, hardware_validation, load_model, profiles


def wall(model, name, scenario):
    phases = experiments.make_mission(name, scenario)
    start = time.perf_counter()
    _core.run_scenario(model, scenario, phases, None)
    return time.perf_counter() - start


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--scenario", default="aerial_transformation")
    parser.add_argument("--duration", type=float, default=10.0, help="simulated seconds per run")
    parser.add_argument("--repeats", type=int, default=3)
    args = parser.parse_args()

    model = load_model()
    hardware = profiles.load_profile("hardware")
    runs = {
        "ideal": experiments.make_scenario(args.scenario, duration=args.duration),
        "ideal_40hz": experiments.make_scenario(args.scenario, duration=args.duration,
                                                control_rate=hardware["control_rate"]),
        "hardware": experiments.make_scenario(args.scenario, duration=args.duration, **hardware),
        "hw+authors": experiments.make_scenario(args.scenario, duration=args.duration,
                                                **{**hardware, **profiles.load_profile("authors")}),
        "world 0": experiments.make_scenario(args.scenario, duration=args.duration,
                                             **hardware_validation.world_overrides(0, "authors")),
    }
    best = {name: float("inf") for name in runs}
    for _ in range(args.repeats):
        for name, scenario in runs.items():
            best[name] = min(best[name], wall(model, args.scenario, scenario))
    print(f"{args.scenario}, {args.duration:g} s simulated, best of {args.repeats}:")
    for name, t in best.items():
        print(f"  {name:11s} {t:7.3f} s wall")
    print(f"  ratio hardware / ideal (same 40 Hz controller): {best['hardware'] / best['ideal_40hz']:.3f}")
    print(f"  ratio hardware / ideal (preset's 100 Hz controller): {best['hardware'] / best['ideal']:.3f}")
    print(f"  ratio hardware + authors / ideal (40 Hz): {best['hw+authors'] / best['ideal_40hz']:.3f}")
    print(f"  ratio world 0 (priors drawn, authors) / ideal (40 Hz): {best['world 0'] / best['ideal_40hz']:.3f}")


if __name__ == "__main__":
    main()
