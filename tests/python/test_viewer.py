"""The replay page: built from a real run, opened in headless Chromium, checked on screenshots."""
import os
import shutil
import subprocess

import numpy as np
import pytest

import spidar
from spidar import experiments, viewer

from conftest import VARIANTS

ON_CI = bool(os.environ.get("CI"))


def _need(ok, what):
    if not ok:
        if ON_CI:
            pytest.fail(f"{what} is missing on CI (scripts/install_deps.sh --test installs it)")
        pytest.skip(f"{what} is not installed")


def _chromium():
    for name in ("chromium", "chromium-browser", "google-chrome"):
        path = shutil.which(name)
        if path:
            return path
    return None


@pytest.fixture(scope="module")
def run():
    # The lift starts at 1 s: by 6 s the leg is well off the floor.
    return experiments.run("leg_lift", duration=6.0, lift_start=1.0)


def test_rpy_quaternion_is_the_models_base_rotation(model):
    rng = np.random.default_rng(5)
    for rpy in rng.uniform(-3.0, 3.0, size=(20, 3)):
        state = model.neutral_state()
        state.base_orientation = viewer.rpy_quaternion(rpy)
        R = model.compute(state).rotation_world_base
        np.testing.assert_allclose(R, viewer.rpy_matrix(rpy), atol=1e-12)
    R = viewer.rpy_matrix([0.3, -0.2, 1.1]) @ viewer.rpy_matrix([-2.0, 0.5, 2.5])
    q = viewer.matrix_quaternion(R[None])[0]
    state = model.neutral_state()
    state.base_orientation = q
    np.testing.assert_allclose(model.compute(state).rotation_world_base, R, atol=1e-12)


def test_visuals_ride_on_moving_bodies(model):
    visuals = viewer.model_visuals(model)
    bodies = {v.body for v in visuals}
    assert "battery1" not in bodies and "foot1" not in bodies      # folded onto link1 / link2
    assert {"baselink", "link1", "thrust1", "roll_module1", "junction1"} <= bodies
    # The foot sphere lands on the foot frame: its visual origin on link2 is FOOT (0.5115, 0, 0).
    foot = [v for v in visuals if v.body == "link2" and v.shape == "sphere"]
    np.testing.assert_allclose(foot[0].origin[:3, 3], [0.5115, 0.0, 0.0])


def test_visuals_are_the_urdfs_as_an_xml_reader_sees_them(model, urdf_path):
    """The description parsed in C++ against an independent reading of the XML: every <visual>
    primitive with its link, origin, size and colour (its own <material> or the named one)."""
    import xml.etree.ElementTree as ET

    root = ET.parse(urdf_path).getroot()
    named = {m.get("name"): [float(v) for v in m.find("color").get("rgba").split()]
             for m in root.findall("material") if m.find("color") is not None}
    expected = []
    for link in root.findall("link"):
        for v in link.findall("visual"):
            (shape,) = list(v.find("geometry"))
            if shape.tag not in ("box", "cylinder", "sphere"):
                continue
            size = {"box": lambda e: [float(x) for x in e.get("size").split()],
                    "cylinder": lambda e: [float(e.get("radius")), float(e.get("length"))],
                    "sphere": lambda e: [float(e.get("radius"))]}[shape.tag](shape)
            origin = v.find("origin")
            xyz = [float(x) for x in (origin.get("xyz", "0 0 0") if origin is not None else "0 0 0").split()]
            material = v.find("material")
            rgba = [0.6, 0.6, 0.6, 1.0]
            if material is not None:
                colour = material.find("color")
                rgba = [float(x) for x in colour.get("rgba").split()] if colour is not None else named[material.get("name")]
            expected.append((link.get("name"), shape.tag, size, xyz, rgba))
    got = [(link.name, v.type, list(v.size), list(v.pose[:3, 3]), list(v.rgba))
           for link in model.description.links for v in link.visuals]
    assert len(got) == len(expected)
    for g, e in zip(sorted(got, key=lambda x: (x[0], x[1], x[3])), sorted(expected, key=lambda x: (x[0], x[1], x[3]))):
        assert g[:2] == e[:2]
        np.testing.assert_allclose(g[2], e[2])
        np.testing.assert_allclose(g[3], e[3], atol=1e-12)
        np.testing.assert_allclose(g[4], e[4], atol=1e-6)


def test_phase_labels_prefer_the_logs_phase_names():
    log = {"time": np.arange(3.0), "mode": np.array([0, 0, 1]), "gait_phase": np.array([-1, 4, -1])}
    label, names = viewer.phase_labels(log)
    assert [names[k] for k in label] == ["terrestrial", "terrestrial: torso shift", "aerial"]
    log.update(phase=np.array([0, 1, 1]), phase_names=np.array(["stand", "takeoff"]))
    label, names = viewer.phase_labels(log)
    assert [names[k] for k in label] == ["stand", "takeoff", "takeoff"]


def test_replay_refuses_another_robots_log(run, tmp_path):
    other = spidar.load_model(next(v for v in VARIANTS if v.name == "spidar_6legs.urdf"))
    with pytest.raises(ValueError, match="pass its URDF"):
        viewer.write_replay(run.log, tmp_path / "x.html", other)


def _screenshot(browser, html, t, out):
    cmd = [browser, "--headless", "--no-sandbox", "--disable-gpu-sandbox", "--use-angle=swiftshader",
           "--enable-unsafe-swiftshader", "--hide-scrollbars", "--window-size=640,480",
           "--virtual-time-budget=4000", f"--user-data-dir={out.parent / 'chromium-profile'}",
           f"--screenshot={out}", f"file://{html}#t={t}"]
    subprocess.run(cmd, check=True, capture_output=True, timeout=180)
    import matplotlib.pyplot as plt
    return plt.imread(out)[..., :3]


def test_replay_draws_the_robot_and_follows_the_time(run, tmp_path):
    _need(_has_meshcat(), "meshcat")
    browser = _chromium()
    _need(browser is not None, "chromium")
    html = viewer.view(run, tmp_path / "replay.html")
    text = html.read_text()
    assert "MeshCat.Viewer" in text
    assert "<script src" not in text and "<link" not in text          # self-contained
    start = _screenshot(browser, html, 0.0, tmp_path / "start.png")
    end = _screenshot(browser, html, 6.0, tmp_path / "end.png")
    # The 3D view, without the label at the top and the slider at the bottom.
    view_start, view_end = start[80:-60], end[80:-60]
    # The torso is red (its URDF material): many strongly red pixels, near the middle.
    red = (view_start[..., 0] > 0.55) & (view_start[..., 1] < 0.3) & (view_start[..., 2] < 0.3)
    assert red.sum() > 200, "no torso drawn"
    rows, cols = np.nonzero(red)
    h, w = red.shape
    assert abs(cols.mean() - w / 2) < w / 4 and abs(rows.mean() - h / 2) < h / 3
    # The link rods are near-black; the floor and sky are not.
    dark = (view_start.max(axis=-1) < 0.25).sum()
    assert dark > 200, "no rods drawn"
    # The lifted leg and the moving rotors change the picture.
    changed = (np.abs(view_end - view_start).max(axis=-1) > 0.1).sum()
    assert changed > 300, f"only {changed} pixels changed between t = 0 and t = 6 s"
    # The same time gives the same picture (the change is the motion, not noise).
    again = _screenshot(browser, html, 0.0, tmp_path / "again.png")[80:-60]
    assert (np.abs(again - view_start).max(axis=-1) > 0.1).sum() < changed / 10


def _has_meshcat():
    import importlib.util

    return importlib.util.find_spec("meshcat") is not None


def test_cli_view_writes_the_replay_beside_the_log(run, tmp_path, capsys):
    _need(_has_meshcat(), "meshcat")
    from spidar import cli, experiments

    np.savez_compressed(tmp_path / "log.npz", **experiments.log_arrays(run.log))  # as write_outputs saves it
    assert cli.main(["view", str(tmp_path)]) == 0
    page = tmp_path / "replay.html"
    assert page.is_file() and str(page) in capsys.readouterr().err  # "wrote ...", a message
    assert '"n_feet":4' in page.read_text()
    with pytest.raises(SystemExit, match="no log.npz"):
        cli.main(["view", str(tmp_path / "missing")])


def test_view_replays_a_streamed_run_even_one_cut_short(tmp_path):
    from spidar import cli, logstream, viewer

    out = tmp_path / "run"
    assert cli.main(["run", "hover", "--duration", "1", "--stream", "--chunk-time", "0.3", "--out", str(out),
                     "-q"]) == 0
    assert cli.main(["view", str(out), "-q"]) == 0
    assert (out / "replay.html").stat().st_size > 10000
    log = viewer.load_log(out)
    assert len(log["time"]) == 100 and list(log["phase_names"]) == ["Hover"]
    # A killed run's stream: its last parts and its closing header lost.
    for part in sorted((out / "log.parquet").glob("part-*.parquet"))[2:]:
        part.unlink()
    header = logstream.file_metadata(out / "log.parquet")
    header.pop("phases")
    (out / "log.parquet" / "_spidar.json").write_text(__import__("json").dumps(header))
    log = viewer.load_log(out)
    assert len(log["time"]) == 60 and list(log["phase_names"]) == ["phase 0"]
    assert cli.main(["view", str(out), "--out", str(tmp_path / "cut.html"), "-q"]) == 0
