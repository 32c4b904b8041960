"""SPIDAR for MuJoCo: an MJCF model with a free base, made from the URDF.

    python -m spidar.mjcf -o spidar.xml                 # the shipped SPIDAR
    python -m spidar.mjcf --urdf my.urdf -o my.xml

    from spidar import mjcf
    model = mjcf.model_spec().compile()                 # a mujoco.MjModel

MuJoCo reads the URDF itself: its `<mujoco><compiler .../></mujoco>` block (written by
urdf/generate.py) keeps every body, so the torso and the fixed parts keep their mass
(15.2105 kg in all), and keeps the `<visual>` shapes as geoms that do not collide (group 1).
A URDF's root link is welded to the world, though; the model here adds to it:

- a free joint `base` on the torso (qpos = position, quaternion w x y z, then the 32 joints
  in the URDF's order: joint1_yaw, joint1_pitch, gimbal1_roll, gimbal1_pitch, ...);
- a site on every rotor frame `thrust{i}` (the frame's origin, +z the thrust axis) and a
  thrust actuator of the same name, a force along that +z with ctrlrange [0, max_thrust]
  from the rotor's `<spidar_rotor>` element (no lag: the control is the thrust);
- gravity (0, 0, -9.80665) m/s^2 and a 1 ms time step, as the testbed's physics.

No floor and no joint actuators: add what a scene needs (the joints' limits, efforts and
velocities are the URDF's). Needs the `mujoco` package, 3.3 or later (pip install mujoco).
"""
import argparse
import sys
from pathlib import Path

GRAVITY = (0.0, 0.0, -9.80665)
TIMESTEP = 0.001


def _mujoco():
    try:
        import mujoco
    except ImportError:
        raise ImportError("the MuJoCo model needs the Python package mujoco: pip install mujoco") from None
    return mujoco


def rotors(urdf):
    """[(thrust frame, max thrust N)] of the robot in `urdf`, in rotor order (the core's
    description of it: the URDF is read once, by the core)."""
    from . import load_model

    model = load_model(urdf)
    return list(zip(model.rotor_names, (float(v) for v in model.max_thrust)))


def model_spec(urdf=None):
    """A mujoco.MjSpec of the robot in `urdf` (default: the shipped SPIDAR) with a free base,
    a site and a thrust actuator per rotor."""
    mujoco = _mujoco()
    if urdf is None:
        from . import default_urdf

        urdf = default_urdf()
    spec = mujoco.MjSpec.from_file(str(urdf))
    base = spec.worldbody.first_body()
    base.add_freejoint(name="base")
    for frame, max_thrust in rotors(urdf):
        spec.body(frame).add_site(name=frame)
        spec.add_actuator(name=frame, trntype=mujoco.mjtTrn.mjTRN_SITE, target=frame, gear=[0, 0, 1, 0, 0, 0],
                          ctrlrange=[0.0, max_thrust], ctrllimited=mujoco.mjtLimited.mjLIMITED_TRUE)
    spec.option.gravity = GRAVITY
    spec.option.timestep = TIMESTEP
    return spec


def to_mjcf(urdf=None):
    """The MJCF text of `model_spec(urdf)`."""
    spec = model_spec(urdf)
    spec.compile()  # the XML writer needs a compiled model (and this checks it)
    return spec.to_xml()


def main(argv=None):
    parser = argparse.ArgumentParser(prog="python -m spidar.mjcf", description=__doc__.splitlines()[0])
    parser.add_argument("--urdf", default=None, help="the robot's URDF (default: the shipped SPIDAR)")
    parser.add_argument("-o", "--output", metavar="FILE.xml", help="output file (default: stdout)")
    args = parser.parse_args(argv)
    try:
        text = to_mjcf(args.urdf)
    except (ImportError, ValueError, OSError) as err:
        raise SystemExit(f"spidar.mjcf: {err}")
    if args.output:
        Path(args.output).write_text(text, encoding="utf-8")
    else:
        sys.stdout.write(text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
