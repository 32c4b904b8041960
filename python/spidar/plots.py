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
    axes[-1].set_xlabel("time [s]")
    if title:
        fig.suptitle(title)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return Path(path)


def thrust_figure(log, path, title=""):
    """Thrust and vectoring angles of every rotor."""
    t = log["time"]
    n = log["thrust"].shape[1]
    labels = [f"rotor {i + 1}" for i in range(n)]
    fig, axes = plt.subplots(3, 1, figsize=(8, 8), sharex=True)
    _lines(axes[0], t, log["thrust"], labels, "thrust [N]")
    _lines(axes[1], t, np.degrees(log["phi"]), labels, "vectoring roll [deg]")
    _lines(axes[2], t, np.degrees(log["theta"]), labels, "vectoring pitch [deg]")
    axes[-1].set_xlabel("time [s]")
    if title:
        fig.suptitle(title)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return Path(path)
