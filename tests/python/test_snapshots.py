"""Snapshot figures: moments chosen from real (short) runs, the robot drawn at each."""
import os

import matplotlib.pyplot as plt
import numpy as np
import pytest

from spidar import experiments, snapshots


@pytest.fixture(scope="module")
def leg_lift():
    return experiments.run("leg_lift", duration=6.0, lift_start=1.0)


def _panels(image, n):
    """The n panels of a one-row snapshot figure (below the title line)."""
    h, w = image.shape[:2]
    return [image[int(0.15 * h):, k * w // n:(k + 1) * w // n] for k in range(n)]


def test_leg_lift_moments_follow_the_lifted_foot(leg_lift):
    moments = snapshots.default_moments("leg_lift", leg_lift.log)
    labels = [label for _, label in moments]
    assert labels[0] == "standing"
    leg = leg_lift.metrics["lifted_leg"]
    up = [w for w, label in moments if label == f"leg {leg + 1} up"]
    assert len(up) == 1
    row = np.searchsorted(leg_lift.log["time"], up[0])
    assert leg_lift.log["stance"][row, leg] == 0 and leg_lift.log["stance"][0, leg] == 1
    times = [w for w, _ in moments]
    assert times == sorted(times)


def test_write_snapshots_draws_each_moment(leg_lift, tmp_path):
    moments = snapshots.default_moments("leg_lift", leg_lift.log)
    path = snapshots.write_snapshots(leg_lift.log, tmp_path / "s.png", None, moments, title="leg lift")
    assert path == tmp_path / "s.png" and path.with_suffix(".pdf").stat().st_size > 1000
    image = plt.imread(path)[..., :3]
    panels = _panels(image, len(moments))
    for panel in panels:
        # The torso's red and the rods' black are in every panel.
        red = (panel[..., 0] > 0.6) & (panel[..., 1] < 0.25) & (panel[..., 2] < 0.25)
        dark = panel.max(axis=-1) < 0.25
        assert red.sum() > 100 and dark.sum() > 100
    # The raised leg changes the picture between "standing" and "leg up".
    k_up = [label for _, label in moments].index(f"leg {leg_lift.metrics['lifted_leg'] + 1} up")
    a, b = panels[0], panels[k_up]
    w = min(a.shape[1], b.shape[1])
    assert (np.abs(a[:, :w] - b[:, :w]).max(axis=-1) > 0.2).sum() > 200


def test_walk_moments_are_the_papers_gait_phases():
    r = experiments.run("walk", duration=25.0)
    moments = dict((label, w) for w, label in snapshots.default_moments("gait", r.log))
    assert "front-left leg" in moments
    row = np.searchsorted(r.log["time"], moments["front-left leg"])
    assert r.log["stance"][row, 0] == 0 and r.log["stance"][row, 1:].all()
    if "torso shift" in moments:
        row = np.searchsorted(r.log["time"], moments["torso shift"])
        assert r.log["gait_phase"][row] == snapshots.TORSO_SHIFT


def test_aerial_transformation_moments_span_the_motion():
    r = experiments.run("aerial_transformation", duration=14.0)
    moments = snapshots.default_moments("transformation", r.log)
    assert [label for _, label in moments][:3] == ["extended", "mid-way", "standing"]
    q = r.log["q"]
    rows = [np.searchsorted(r.log["time"], w) for w, _ in moments[:3]]
    motion = [np.linalg.norm(q[k] - q[0]) for k in rows]
    assert motion[0] < 0.05 * motion[2] and 0.3 * motion[2] < motion[1] < 0.8 * motion[2]


def test_write_video_renders_an_mp4(leg_lift, tmp_path):
    if not os.environ.get("CI"):       # on CI, install_deps.sh --test installs it
        pytest.importorskip("imageio_ffmpeg")
    log = {k: v for k, v in leg_lift.log.items()}
    path = snapshots.write_video(log, tmp_path / "run.mp4", fps=5, speed=3.0)
    data = path.read_bytes()
    assert len(data) > 5000 and data[4:8] == b"ftyp"
