"""The README's hardware-profile tables (spidar.hardware_validation): validation over seeds
and the sensitivity of each effect, for the aerial transformation (40 Hz), leg lift and
seamless experiments.

    python scripts/hardware_tables.py --out results/hardware.json [--scenarios ...] [--seeds 0 1 2 3 4] [--jobs 2]
    python scripts/hardware_tables.py --table results/hardware.json   # markdown tables
    python scripts/hardware_tables.py --worlds 20 --out results/hardware_worlds.json --jobs 2
        # 20 worlds drawn from the priors, our controller and the authors': the band table

The package ships the full collection as spidar/profiles/hardware_validation.json; copy a new
one there after changing the profile or an effect.
"""
import argparse
from pathlib import Path
import json

from spidar import hardware_validation as hv


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--out", type=Path, default=Path("results/hardware.json"))
    parser.add_argument("--scenarios", nargs="*", default=list(hv.SCENARIOS))
    parser.add_argument("--seeds", nargs="*", type=int, default=[0, 1, 2, 3, 4])
    parser.add_argument("--jobs", type=int, default=1, help="runs in parallel (processes)")
    parser.add_argument("--table", type=Path, help="print the tables of a results file and stop")
    parser.add_argument("--worlds", type=int, default=0,
                        help="draw this many worlds from the priors (world 0..N-1) and print their bands")
    args = parser.parse_args()
    if args.worlds:
        if args.table:
            results = json.loads(args.table.read_text())
        else:
            results = hv.collect_worlds(args.scenarios, range(args.worlds), out=args.out, jobs=args.jobs)
        print(hv.band_table(results))
        kept = {c: hv.calibrate(results, c) for c in hv.CONTROLLERS}
        print("\nCalibrated on the aerial transformation alone (the quarter of the worlds closest to "
              "the paper's there; the leg lift and the walk held out): worlds "
              + "; ".join(f"{c} {sorted(w)}" for c, w in kept.items()) + "\n")
        print(hv.band_table(results, worlds=kept))
        return
    if args.table:
        results = json.loads(args.table.read_text())
    else:
        results = hv.collect(args.scenarios, args.seeds, args.out, args.jobs)
    print(hv.validation_table(results))
    print(hv.sensitivity_tables(results))


if __name__ == "__main__":
    main()
