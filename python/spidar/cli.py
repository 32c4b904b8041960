"""Command line: `spidar info`, later `spidar run SCENARIO`, `spidar sweep`, `spidar tune`."""
import argparse
import sys

import numpy as np

from . import load_model


def cmd_info(args):
    model = load_model(args.urdf)
    print(f"robot '{model.name}' from {model.source}")
    print(f"  mass {model.total_mass:.4f} kg, {model.num_joints} leg joints, "
          f"{model.num_rotors} rotor modules, {model.num_feet} feet, {model.num_segments} segments")
    print(f"  max thrust per rotor {model.max_thrust.min():.1f} N; "
          f"hover thrust {model.total_mass * 9.80665 / model.num_rotors:.2f} N per rotor")
    data = model.compute(model.neutral_state())
    span = np.ptp(data.contact_position_world[:, :2], axis=0)
    print(f"  extended pose: CoG {np.round(data.cog_base, 4)} m, feet span {np.round(span, 3)} m")
    print("  inertia about the CoG [kg m^2]:")
    for row in data.inertia:
        print("   ", np.array2string(row, precision=5, suppress_small=True))
    return 0


def main(argv=None):
    parser = argparse.ArgumentParser(prog="spidar", description=__doc__)
    sub = parser.add_subparsers(dest="command", required=True)
    info = sub.add_parser("info", help="load the robot and print its model summary")
    info.add_argument("--urdf", default=None, help="URDF file (default: the shipped SPIDAR)")
    info.set_defaults(func=cmd_info)
    args = parser.parse_args(argv)
    return args.func(args)


if __name__ == "__main__":
    sys.exit(main())
