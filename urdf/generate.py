#!/usr/bin/env python3
"""Write the SPIDAR URDF: a torso with N legs of L links, a dual-rotor module on every link.

    python3 urdf/generate.py                        # SPIDAR itself (4 legs x 2 links) to stdout
    python3 urdf/generate.py -o urdf/spidar.urdf
    python3 urdf/generate.py --legs 6 --links-per-leg 2 -o urdf/variants/spidar_6legs.urdf

Leg k (k = 1..N) leaves the torso at yaw 45 deg + (360 deg / N)(k - 1); its j-th link
(j = 1..L) is link i = (k - 1) L + j. Frames, units and names: urdf/README.md.
Standard library only.
"""

import argparse
import math
import sys
import xml.etree.ElementTree as ET


def box_inertia(mass, dx, dy, dz):
    """(ixx, iyy, izz, ixy, ixz, iyz) of a solid box of the given edge lengths about its centre."""
    return (mass / 12.0 * (dy * dy + dz * dz),
            mass / 12.0 * (dx * dx + dz * dz),
            mass / 12.0 * (dx * dx + dy * dy), 0.0, 0.0, 0.0)


# --------------------------------------------------------------------------------------
# Parameters. From the authors' published robot model and the paper's Table I (Sec. V-A),
# unless marked otherwise. SI units: m, kg, kg m^2, rad, N, N m, s.
# Inertias are about the COM, in the link's own frame: (ixx, iyy, izz, ixy, ixz, iyz).
# --------------------------------------------------------------------------------------
PARTS = {
    # name            mass kg  COM in own frame m        inertia kg m^2
    "torso":         (1.1780, (0.0, 0.0, 0.027),        (0.009512, 0.009512, 0.017150, 0.0, 0.0, 0.0)),
    # Appendix A gives only "small (<= 1.5e-4)": modelled as boxes (sizes chosen here).
    "flight_board":  (0.0354, (0.0, 0.0, 0.0),          box_inertia(0.0354, 0.05, 0.05, 0.015)),
    "computer":      (0.1411, (0.0, 0.0, 0.0),          box_inertia(0.1411, 0.09, 0.06, 0.02)),
    "hip_junction":  (0.103,  (0.028, 0.007, 0.003),    (8.7e-5, 8.7e-5, 9.6e-5, 1.6e-5, -1.0e-5, 0.0)),
    "knee_junction": (0.095,  (0.026, 0.004, 0.004),    (7.4e-5, 7.9e-5, 7.9e-5, 0.0, 0.0, 0.0)),
    "standoff":      (0.027,  (0.0, 0.0, -0.046),       (2.9e-5, 2.9e-5, 2.0e-6, 0.0, 0.0, 0.0)),
    "inner_link":    (0.523,  (0.257, -0.002, 0.004),   (0.000519, 0.021290, 0.020931, 0.0, 0.001893, 0.0)),
    "outer_link":    (0.347,  (0.157, 0.015, 0.0),      (0.000276, 0.008551, 0.008772, -0.000606, 0.0, 0.0)),
    "battery":       (0.417,  (0.0, 0.0, 0.0),          (9.9e-5, 7.0e-4, 6.73e-4, 0.0, 0.0, 0.0)),
    "roll_module":   (0.275,  (0.0146, -0.0007, -0.0219), (0.000456, 0.000504, 0.000157, 0.0, -0.000125, 0.0)),
    "pitch_module":  (0.434,  (0.0, 0.0, 0.0),          (0.007595, 0.000401, 0.007781, 0.0, 0.0, 0.0)),
    "foot":          (0.09,   (0.007, 0.0, 0.0),        (5.5e-5, 4.7e-5, 5.5e-5, 0.0, 0.0, 0.0)),
}

# Joint and fixed-part origins, in the parent frame (m).
HIP_RADIUS = 0.173                        # first yaw joint of a leg, from the torso axis
HIP_Z = -0.0155                           # ... and its height in the torso frame
FIRST_LEG_YAW = math.radians(45.0)        # leg 1 (front left); the others counter-clockwise
YAW_TO_PITCH = (0.0515, 0.0, 0.0)         # joint{i}_pitch on junction{i}
LINK_TIP = (0.523, 0.0, 0.0)              # next joint{i+1}_yaw on link{i}
GIMBAL_ROLL = (0.268, 0.0, 0.0)           # gimbal{i}_roll on link{i}
GIMBAL_PITCH = (-0.0065, 0.0, -0.027)     # gimbal{i}_pitch on roll_module{i}
FOOT = (0.5115, 0.0, 0.0)                 # foot{k} (sphere centre) on the last link of leg k
BATTERY_INNER = (0.430, 0.0, -0.039)      # battery{i} on the first link of a leg
BATTERY_OUTER = (0.410, 0.0, -0.039)      # battery{i} on the other links
STANDOFF = (0.0, 0.0, 0.0)                # standoff{i} on junction{i} (its COM is below)
# Not in Appendix A (placement chosen here): boards on the torso axis, so the CoG stays on it.
FLIGHT_BOARD = (0.0, 0.0, 0.06)
COMPUTER = (0.0, 0.0, 0.085)

# Collision shapes (m).
TORSO_RADIUS, TORSO_LENGTH, TORSO_Z = 0.169, 0.093, 0.027
ROD_RADIUS = 0.025
ROD_SPAN = (0.06, 0.47)                   # along the link x; stops short of the foot sphere
FOOT_RADIUS = 0.04

# Visual shapes (m): simple primitives for viewers and figures; they change no physics.
# From the paper's Table I: link length 0.54 m, 5-inch propellers in ducts (Sec. V-A).
LINK_ROD_RADIUS = 0.012                   # CFRP link rod
DUCT_RADIUS = 0.5 * 5 * 0.0254 + 0.008    # a 5-inch propeller plus the duct wall
DUCT_LENGTH = 0.07                        # two counter-rotating propellers, one above the other
JUNCTION_BOX = (0.075, 0.055, 0.055)      # hip/knee module, spans both joint axes
ROLL_BOX = (0.05, 0.04, 0.045)            # vectoring-roll servo on the rod
BATTERY_BOX = (0.13, 0.045, 0.035)        # 6S 3 Ah pack under the rod
STANDOFF_RADIUS, STANDOFF_LENGTH = 0.008, 0.09
# name: rgba
MATERIALS = {
    "torso": (0.75, 0.12, 0.12, 1.0),
    "board": (0.15, 0.45, 0.15, 1.0),
    "rod": (0.15, 0.15, 0.15, 1.0),
    "joint": (0.75, 0.75, 0.78, 1.0),
    "servo": (0.25, 0.25, 0.3, 1.0),
    "duct": (0.2, 0.45, 0.85, 0.75),
    "battery": (0.9, 0.7, 0.15, 1.0),
    "foot": (0.1, 0.1, 0.1, 1.0),
}

# Joint limits: (lower rad, upper rad, effort N m, velocity rad/s). the paper's Table I (Sec. V-A).
LEG_LIMIT = (-math.pi / 2, math.pi / 2, 6.5, 0.34)
GIMBAL_ROLL_LIMIT = (-math.pi, math.pi, 1.5, 4.2)
GIMBAL_PITCH_LIMIT = (-math.pi / 2, math.pi / 2, 1.5, 4.2)

# Per-rotor parameters of the <spidar_rotor> extension element.
ROTOR = {
    "max_thrust": 42.0,         # N, combined thrust bound of one dual-rotor module
    "time_constant": 0.01,      # s, first-order thrust lag
    "thrust_noise_std": 0.1,    # N, standard deviation of the thrust noise
}

# MuJoCo's URDF extension (other URDF parsers ignore the element): keep every body, the torso
# and the fixed parts too (by default MuJoCo fuses fixed children into their parents and the
# root into the world, dropping the torso's 1.35 kg with it), and keep the <visual> shapes, as
# geoms that do not collide. The base is still welded to the world: URDF has no free root joint
# (python -m spidar.mjcf writes an MJCF with one).
MUJOCO_COMPILER = {"fusestatic": "false", "discardvisual": "false", "angle": "radian"}

AXIS_X, AXIS_Y, AXIS_Z = (1.0, 0.0, 0.0), (0.0, 1.0, 0.0), (0.0, 0.0, 1.0)
ZERO = (0.0, 0.0, 0.0)


# --------------------------------------------------------------------------------------
# Checks
# --------------------------------------------------------------------------------------
def _principal_minors(m):
    """All principal minors of a symmetric 3x3 matrix (3 of order 1, 3 of order 2, the det)."""
    minors = [m[0][0], m[1][1], m[2][2]]
    for a, b in ((0, 1), (0, 2), (1, 2)):
        minors.append(m[a][a] * m[b][b] - m[a][b] * m[b][a])
    det = (m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1])
           - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0])
           + m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0]))
    return minors + [det]


def check_part(name, mass, inertia):
    """Fail loudly unless mass > 0 and the inertia is positive definite and physical.

    Physical: the principal moments satisfy the triangle inequality I_a + I_b >= I_c,
    i.e. the second-moment matrix tr(I)/2 * E - I is positive semi-definite.
    """
    ixx, iyy, izz, ixy, ixz, iyz = inertia
    trace = ixx + iyy + izz
    if not mass > 0.0 or not trace > 0.0:
        raise SystemExit(f"generate.py: part '{name}': mass and inertia must be positive")
    # Scale to unit trace so that one tolerance fits every part.
    t = [[v / trace for v in row] for row in ((ixx, ixy, ixz), (ixy, iyy, iyz), (ixz, iyz, izz))]
    second = [[(0.5 if r == c else 0.0) - t[r][c] for c in range(3)] for r in range(3)]
    minors = _principal_minors(t)
    if not all(v > 0.0 for v in (minors[0], minors[3], minors[6])):   # Sylvester's criterion
        raise SystemExit(f"generate.py: part '{name}': inertia is not positive definite")
    if any(v < -1e-12 for v in _principal_minors(second)):
        raise SystemExit(f"generate.py: part '{name}': principal moments violate the"
                         " triangle inequality")


# --------------------------------------------------------------------------------------
# XML helpers
# --------------------------------------------------------------------------------------
def num(x):
    """A number with 10 significant digits, no negative zero."""
    if abs(x) < 1e-12:
        x = 0.0
    return f"{x:.10g}"


def vec(v):
    return " ".join(num(x) for x in v)


def add_link(robot, name, part, collision=None, visuals=()):
    """<link> with the inertial of PARTS[part], optional <visual> Elements and an optional
    collision (an Element)."""
    mass, com, inertia = PARTS[part]
    link = ET.SubElement(robot, "link", name=name)
    inertial = ET.SubElement(link, "inertial")
    ET.SubElement(inertial, "origin", xyz=vec(com), rpy=vec(ZERO))
    ET.SubElement(inertial, "mass", value=num(mass))
    ixx, iyy, izz, ixy, ixz, iyz = inertia
    ET.SubElement(inertial, "inertia", ixx=num(ixx), ixy=num(ixy), ixz=num(ixz),
                  iyy=num(iyy), iyz=num(iyz), izz=num(izz))
    for v in visuals:
        link.append(v)
    if collision is not None:
        link.append(collision)
    return link


def visual(geometry, material, xyz=ZERO, rpy=ZERO, **size):
    """<visual> with one <geometry> child (box: size; cylinder: radius, length; sphere:
    radius) and a material named in MATERIALS."""
    elem = ET.Element("visual")
    ET.SubElement(elem, "origin", xyz=vec(xyz), rpy=vec(rpy))
    geom = ET.SubElement(elem, "geometry")
    ET.SubElement(geom, geometry, {k: vec(v) if isinstance(v, tuple) else num(v) for k, v in size.items()})
    ET.SubElement(elem, "material", name=material)
    return elem


def collision(geometry, xyz=ZERO, rpy=ZERO, **size):
    """<collision> with one <geometry> child (cylinder: radius, length; sphere: radius)."""
    elem = ET.Element("collision")
    ET.SubElement(elem, "origin", xyz=vec(xyz), rpy=vec(rpy))
    geom = ET.SubElement(elem, "geometry")
    ET.SubElement(geom, geometry, {k: num(v) for k, v in size.items()})
    return elem


def add_joint(robot, name, parent, child, xyz, rpy=ZERO, axis=None, limit=None):
    """<joint>: revolute when axis and limit are given, fixed otherwise."""
    kind = "fixed" if axis is None else "revolute"
    joint = ET.SubElement(robot, "joint", name=name, type=kind)
    ET.SubElement(joint, "origin", xyz=vec(xyz), rpy=vec(rpy))
    ET.SubElement(joint, "parent", link=parent)
    ET.SubElement(joint, "child", link=child)
    if axis is not None:
        lower, upper, effort, velocity = limit
        ET.SubElement(joint, "axis", xyz=vec(axis))
        ET.SubElement(joint, "limit", lower=num(lower), upper=num(upper),
                      effort=num(effort), velocity=num(velocity))
    return joint


def add_fixed(robot, parent, child, part, xyz, collision=None, visuals=()):
    """A fixed child link and its joint '{child}_joint'."""
    add_joint(robot, f"{child}_joint", parent, child, xyz)
    add_link(robot, child, part, collision, visuals)


def rod(length, radius, material):
    """A <visual> cylinder along the link's x axis from its origin to x = length."""
    return visual("cylinder", material, (0.5 * length, 0.0, 0.0), (0.0, math.pi / 2, 0.0),
                  radius=radius, length=length)


# --------------------------------------------------------------------------------------
# The robot
# --------------------------------------------------------------------------------------
def build(n_legs, links_per_leg):
    """The <robot> element for n_legs legs of links_per_leg links each."""
    for part, (mass, _, inertia) in PARTS.items():
        check_part(part, mass, inertia)
    robot = ET.Element("robot", name="spidar")
    robot.append(ET.Comment(
        f" Generated by urdf/generate.py ({n_legs} legs x {links_per_leg} links): edit the"
        " script, not this file. Frames and units: urdf/README.md. "))

    # Torso and the boards on it.
    for name, rgba in MATERIALS.items():
        material = ET.SubElement(robot, "material", name=name)
        ET.SubElement(material, "color", rgba=vec(rgba))
    robot.append(ET.Comment(" torso "))
    add_link(robot, "baselink", "torso",
             collision("cylinder", (0.0, 0.0, TORSO_Z), radius=TORSO_RADIUS, length=TORSO_LENGTH),
             [visual("cylinder", "torso", (0.0, 0.0, TORSO_Z), radius=TORSO_RADIUS, length=TORSO_LENGTH)])
    add_fixed(robot, "baselink", "flight_board", "flight_board", FLIGHT_BOARD,
              visuals=[visual("box", "board", size=(0.05, 0.05, 0.015))])
    add_fixed(robot, "baselink", "computer", "computer", COMPUTER,
              visuals=[visual("box", "board", size=(0.09, 0.06, 0.02))])

    rod_length = ROD_SPAN[1] - ROD_SPAN[0]
    rod_centre = (0.5 * (ROD_SPAN[0] + ROD_SPAN[1]), 0.0, 0.0)
    for k in range(1, n_legs + 1):
        yaw = FIRST_LEG_YAW + 2.0 * math.pi * (k - 1) / n_legs
        for j in range(1, links_per_leg + 1):
            i = (k - 1) * links_per_leg + j
            first, last = j == 1, j == links_per_leg
            robot.append(ET.Comment(f" leg {k}, module {i} ({'hip' if first else 'knee'}) "))

            # Joint module: yaw, then pitch (positive pitch turns the link down).
            if first:
                add_joint(robot, f"joint{i}_yaw", "baselink", f"junction{i}",
                          (HIP_RADIUS * math.cos(yaw), HIP_RADIUS * math.sin(yaw), HIP_Z),
                          (0.0, 0.0, yaw), AXIS_Z, LEG_LIMIT)
            else:
                add_joint(robot, f"joint{i}_yaw", f"link{i - 1}", f"junction{i}",
                          LINK_TIP, ZERO, AXIS_Z, LEG_LIMIT)
            add_link(robot, f"junction{i}", "hip_junction" if first else "knee_junction",
                     visuals=[visual("box", "joint", (0.5 * YAW_TO_PITCH[0], 0.0, 0.0), size=JUNCTION_BOX)])
            add_joint(robot, f"joint{i}_pitch", f"junction{i}", f"link{i}",
                      YAW_TO_PITCH, ZERO, AXIS_Y, LEG_LIMIT)
            add_link(robot, f"link{i}", "inner_link" if first else "outer_link",
                     collision("cylinder", rod_centre, (0.0, math.pi / 2, 0.0),
                               radius=ROD_RADIUS, length=rod_length),
                     [rod(FOOT[0] if last else LINK_TIP[0], LINK_ROD_RADIUS, "rod")])

            # Rotor module: vectoring roll (along the rod), vectoring pitch, thrust frame.
            add_joint(robot, f"gimbal{i}_roll", f"link{i}", f"roll_module{i}",
                      GIMBAL_ROLL, ZERO, AXIS_X, GIMBAL_ROLL_LIMIT)
            add_link(robot, f"roll_module{i}", "roll_module",
                     visuals=[visual("box", "servo", size=ROLL_BOX)])
            add_joint(robot, f"gimbal{i}_pitch", f"roll_module{i}", f"thrust{i}",
                      GIMBAL_PITCH, ZERO, AXIS_Y, GIMBAL_PITCH_LIMIT)
            # The duct turns with both vectoring angles: its axis is the thrust axis +z.
            add_link(robot, f"thrust{i}", "pitch_module",
                     visuals=[visual("cylinder", "duct", radius=DUCT_RADIUS, length=DUCT_LENGTH)])
            ET.SubElement(robot, "spidar_rotor", {"frame": f"thrust{i}",
                                                  **{k_: repr(float(v)) for k_, v in ROTOR.items()}})

            # Fixed parts: stand-off under the junction, battery, foot at the leg's end.
            add_fixed(robot, f"junction{i}", f"standoff{i}", "standoff", STANDOFF,
                      visuals=[visual("cylinder", "servo", (0.0, 0.0, -0.5 * STANDOFF_LENGTH),
                                      radius=STANDOFF_RADIUS, length=STANDOFF_LENGTH)])
            add_fixed(robot, f"link{i}", f"battery{i}", "battery",
                      BATTERY_INNER if first else BATTERY_OUTER,
                      visuals=[visual("box", "battery", size=BATTERY_BOX)])
            if last:
                add_fixed(robot, f"link{i}", f"foot{k}", "foot", FOOT,
                          collision("sphere", radius=FOOT_RADIUS),
                          [visual("sphere", "foot", radius=FOOT_RADIUS)])
    # Last, so that the line numbers of the links and joints above stay where they were.
    robot.append(ET.Comment(" for MuJoCo (ignored by other URDF parsers) "))
    ET.SubElement(ET.SubElement(robot, "mujoco"), "compiler", MUJOCO_COMPILER)
    return robot


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--legs", type=int, default=4, metavar="N", help="number of legs (default 4)")
    parser.add_argument("--links-per-leg", type=int, default=2, metavar="L",
                        help="links per leg (default 2)")
    parser.add_argument("-o", "--output", metavar="PATH", help="output file (default: stdout)")
    args = parser.parse_args(argv)
    if args.legs < 1 or args.links_per_leg < 1:
        parser.error("--legs and --links-per-leg must be at least 1")

    tree = ET.ElementTree(build(args.legs, args.links_per_leg))
    ET.indent(tree, space="  ")
    text = '<?xml version="1.0"?>\n' + ET.tostring(tree.getroot(), encoding="unicode") + "\n"
    if args.output:
        with open(args.output, "w", encoding="utf-8", newline="\n") as f:
            f.write(text)
    else:
        sys.stdout.write(text)


if __name__ == "__main__":
    main()
