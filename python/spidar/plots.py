"""The paper's figures from a run's log (matplotlib, no display needed)."""
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

AXES = ("x", "y", "z")
ANGLES = ("roll", "pitch", "yaw")


def _lines(ax, t, values, labels, ylabel):
    for k, label in enumerate(labels):
        ax.plot(t, values[:, k], label=label, lw=1)
    ax.set_ylabel(ylabel)
    ax.grid(alpha=0.3)
    ax.legend(loc="upper right", fontsize=7, ncol=min(len(labels), 4))


def _save(fig, axes, path, title):
    axes[-1].set_xlabel("time [s]")
    if title:
        fig.suptitle(title)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return Path(path)


def aerial_figure(log, path, title=""):
    """Position errors, rotation errors, joint angles and joint torques (the paper's
    aerial-transformation figure). Joint plots show one leg (its joints share the motion)."""
    t = log["time"]
    names = list(log["joint_names"])
    leg = [k for k, n in enumerate(names) if n in ("joint1_pitch", "joint2_pitch", "joint1_yaw", "joint2_yaw")]
    fig, axes = plt.subplots(4, 1, figsize=(8, 10), sharex=True)
    _lines(axes[0], t, log["position_error"], [f"e_{a}" for a in AXES], "position error [m]")
    _lines(axes[1], t, log["rotation_error_deg"], [f"e_{a}" for a in ANGLES], "rotation error [deg]")
    _lines(axes[2], t, log["q"][:, leg], [names[k] for k in leg], "joint angle [rad]")
    _lines(axes[3], t, log["joint_torque"][:, leg], [names[k] for k in leg], "joint torque [Nm]")
    return _save(fig, axes, path, title)


def thrust_figure(log, path, title=""):
    """Thrust and vectoring angles of every rotor."""
    t = log["time"]
    n = log["thrust"].shape[1]
    labels = [f"rotor {i + 1}" for i in range(n)]
    fig, axes = plt.subplots(3, 1, figsize=(8, 8), sharex=True)
    _lines(axes[0], t, log["thrust"], labels, "thrust [N]")
    _lines(axes[1], t, np.degrees(log["phi"]), labels, "vectoring roll [deg]")
    _lines(axes[2], t, np.degrees(log["theta"]), labels, "vectoring pitch [deg]")
    return _save(fig, axes, path, title)


def walk_figure(log, path, title=""):
    """Base position and orientation during walking and flight (the paper's seamless figure);
    the aerial part is shaded."""
    t = log["time"]
    fig, axes = plt.subplots(3, 1, figsize=(8, 8), sharex=True)
    _lines(axes[0], t, log["base_position"], [f"base {a}" for a in AXES], "base position [m]")
    _lines(axes[1], t, np.degrees(log["base_rpy"]), list(ANGLES), "base orientation [deg]")
    _lines(axes[2], t, log["thrust"], [f"rotor {i + 1}" for i in range(log["thrust"].shape[1])], "thrust [N]")
    aerial = log["mode"] == 1
    if aerial.any():
        for ax in axes:
            ax.axvspan(t[aerial][0], t[-1], color="tab:blue", alpha=0.08, lw=0)
        axes[0].text(t[aerial][0], axes[0].get_ylim()[1], " flight", va="top", fontsize=8)
    return _save(fig, axes, path, title)


def leg_lift_figure(log, path, leg_rotors, title="", torque_bounds=()):
    """The paper's leg-lifting figure: (A, B) inner (hip) pitch angles and torques of every
    leg, (C, D) outer (knee) pitch angles and torques, (E, F) base position and rotation
    errors, (G) thrust of the lifted leg's rotors, (H) thrust of the other rotors.
    torque_bounds: (label, value) pairs drawn as +-value on the torque axes. Joint names
    follow urdf/README.md: leg k (from 0) has links k*n+1 .. k*n+n, n links per leg."""
    t = log["time"]
    names = list(log["joint_names"])
    num_rotors, num_legs = log["thrust"].shape[1], log["stance"].shape[1]
    per_leg = num_rotors // num_legs
    inner = [names.index(f"joint{k * per_leg + 1}_pitch") for k in range(num_legs)]
    outer = [names.index(f"joint{k * per_leg + per_leg}_pitch") for k in range(num_legs)]
    others = [i for i in range(num_rotors) if i not in leg_rotors]
    fig, grid = plt.subplots(4, 2, figsize=(13, 11), sharex=True)
    axes = grid.T.ravel()  # column-major: A..D on the left, E..H on the right
    _lines(axes[0], t, log["q"][:, inner], [names[k] for k in inner], "(A) hip pitch [rad]")
    _lines(axes[1], t, log["joint_torque"][:, inner], [names[k] for k in inner], "(B) hip torque [Nm]")
    _lines(axes[2], t, log["q"][:, outer], [names[k] for k in outer], "(C) knee pitch [rad]")
    _lines(axes[3], t, log["joint_torque"][:, outer], [names[k] for k in outer], "(D) knee torque [Nm]")
    for ax in (axes[1], axes[3]):
        for (label, bound), style in zip(torque_bounds, ("--", ":")):
            for sign in (1, -1):
                ax.axhline(sign * bound, color="k", linestyle=style, linewidth=0.8,
                           label=label if sign > 0 else None)
        if torque_bounds:
            ax.legend(loc="upper right", fontsize=7, ncol=3)
    _lines(axes[4], t, log["position_error"], [f"e_{a}" for a in AXES], "(E) base position error [m]")
    _lines(axes[5], t, log["rotation_error_deg"], [f"e_{a}" for a in ANGLES], "(F) base rotation error [deg]")
    _lines(axes[6], t, log["thrust"][:, leg_rotors], [f"rotor {i + 1}" for i in leg_rotors], "(G) lifted leg thrust [N]")
    _lines(axes[7], t, log["thrust"][:, others], [f"rotor {i + 1}" for i in others], "(H) other thrusts [N]")
    grid[-1, 0].set_xlabel("time [s]")
    return _save(fig, axes, path, title)
