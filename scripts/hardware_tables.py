"""The README's hardware-profile tables (spidar.hardware_validation), from one command.

    python scripts/hardware_tables.py --worlds 20 --sensitivity 3 --out results/hardware_worlds.json --jobs 2 --ship
        # 20 worlds drawn from the priors, each with our controller and the authors' (the robot's
        # estimator on), and worlds 0-2 of the authors' with each effect taken out: the band
        # tables (true state and the robot's estimate), the calibrated bands and the sensitivity
        # table; --ship copies the results into the package (profiles/hardware_worlds.json)
    python scripts/hardware_tables.py --worlds 20 --table results/hardware_worlds.json   # tables only
    python scripts/hardware_tables.py --out results/hardware.json [--seeds 0 1 2 3 4]
        # the older single-profile collection over seeds (profiles/hardware_validation.json)

A collection keeps every finished run in its --out file and goes on where it stopped.
"""
import argparse
import json
import shutil
from pathlib import Path

from spidar import hardware_validation as hv, profiles


def world_tables(results, sensitivity):
    parts = ["## Bands over the worlds, from the true state\n", hv.band_table(results),
             "\n## Bands over the worlds, from the robot's estimate (what the paper plots)\n",
             hv.band_table(results, seen=True)]
    kept = {c: hv.calibrate(results, c, seen=True) for c in hv.CONTROLLERS}
    parts += ["\n## Calibrated on the aerial transformation alone (the quarter of the worlds closest to the paper "
              "there, from the robot's estimate; the leg lift and the walk held out): worlds "
              + "; ".join(f"{c} {sorted(w)}" for c, w in kept.items()) + "\n",
              hv.band_table(results, worlds=kept, seen=True)]
    if sensitivity:
        parts += ["\n## Each effect's part of the error, over the paper's number (authors' controller, "
                  "median over the worlds run with each effect taken out)\n",
                  hv.sensitivity_table(results, "authors", seen=True)]
    return "\n".join(parts)


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--out", type=Path, default=Path("results/hardware.json"))
    parser.add_argument("--scenarios", nargs="*", default=list(hv.SCENARIOS))
    parser.add_argument("--seeds", nargs="*", type=int, default=[0, 1, 2, 3, 4])
    parser.add_argument("--jobs", type=int, default=1, help="runs in parallel (processes)")
    parser.add_argument("--table", type=Path, help="print the tables of a results file and stop")
    parser.add_argument("--worlds", type=int, default=0,
                        help="draw this many worlds from the priors (world 0..N-1) and print their bands")
    parser.add_argument("--sensitivity", type=int, default=0, metavar="K",
                        help="with --worlds: also worlds 0..K-1 of the authors' controller with each effect taken out")
    parser.add_argument("--ship", action="store_true",
                        help="with --worlds: copy the results into the package (profiles/hardware_worlds.json)")
    args = parser.parse_args()
    if args.worlds:
        if args.table:
            results = json.loads(args.table.read_text())
        else:
            results = hv.collect_worlds(args.scenarios, range(args.worlds), out=args.out, jobs=args.jobs)
            if args.sensitivity:
                results = hv.collect_sensitivity(args.scenarios, range(args.sensitivity), "authors", out=args.out,
                                                 jobs=args.jobs)
            if args.ship:
                shutil.copyfile(args.out, profiles.PROFILE_DIR / "hardware_worlds.json")
        print(world_tables(results, args.sensitivity or args.table is not None))
        return
    if args.table:
        results = json.loads(args.table.read_text())
    else:
        results = hv.collect(args.scenarios, args.seeds, args.out, args.jobs)
    print(hv.validation_table(results))
    print(hv.sensitivity_tables(results))


if __name__ == "__main__":
    main()
