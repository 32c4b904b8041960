"""The replay and the snapshots draw the terrain a run stood on: its top surface as the map
gives it, nothing over a gap, the floor only where the plane is."""
import json

import numpy as np
import pytest

from spidar import _core, experiments, snapshots, viewer


def box_terrain(plane=True):
    t = _core.Terrain()
    t.plane = plane
    box = _core.TerrainBox()
    box.position, box.size = [0.5, 0.0, 0.0], [0.42, 0.42, 0.1]  # edges between the 0.05 m samples
    t.boxes = [box]
    return t


@pytest.fixture(scope="module")
def short_run():
    return experiments.run("hover", duration=0.3)


def test_terrain_mesh_is_the_maps_surface_and_leaves_the_floor_to_the_plane():
    ground = _core.TerrainMap(box_terrain())
    vertices, faces = viewer.terrain_mesh(ground, (-1.0, -1.0), (1.0, 1.0), spacing=0.05, plane=True)
    assert faces.min() >= 0 and faces.max() == len(vertices) - 1  # every vertex used, none missing
    np.testing.assert_allclose(vertices[:, 2], ground.heights(vertices[:, 0], vertices[:, 1]))
    assert vertices[:, 2].max() == pytest.approx(0.1)
    # on the plane only the box and the quads climbing it: nothing farther than a sample away
    assert np.all(np.abs(vertices[:, 0] - 0.5) <= 0.21 + 0.05)
    assert np.all(np.abs(vertices[:, 1]) <= 0.21 + 0.05)
    _, all_faces = viewer.terrain_mesh(ground, (-1.0, -1.0), (1.0, 1.0), spacing=0.05, plane=False)
    assert len(all_faces) == 2 * 40 * 40 > len(faces)


def test_no_triangle_spans_a_gap():
    ground = _core.TerrainMap(box_terrain(plane=False))  # the box alone: around it nothing
    vertices, faces = viewer.terrain_mesh(ground, (-1.0, -1.0), (1.0, 1.0), spacing=0.05)
    assert np.isfinite(ground.heights(vertices[:, 0], vertices[:, 1])).all()
    np.testing.assert_allclose(vertices[:, 2], 0.1)
    assert len(faces) == 2 * 8 * 8  # the 9 x 9 samples on the 0.42 m square: 8 x 8 cells


def test_replay_draws_the_terrain_and_the_floor_only_with_the_plane(short_run, tmp_path):
    def commands(terrain):
        html = viewer.write_replay(short_run.log, tmp_path / "r.html", terrain=terrain).read_text()
        start = html.index('"commands":')
        return html[start:start + 2_000_000]
    plain = commands(None)
    assert '"/spidar/terrain"' not in plain and '"/spidar/floor"' in plain
    boxed = commands(box_terrain())
    assert '"/spidar/terrain"' in boxed and '"/spidar/floor"' in boxed
    alone = commands(box_terrain(plane=False))
    assert '"/spidar/terrain"' in alone and '"/spidar/floor"' not in alone


def test_a_run_directory_replays_on_its_saved_terrain(tmp_path):
    table = {"plane": True, "boxes": [{"position": [0.5, 0.0, 0.0], "size": [0.4, 0.4, 0.1]}]}
    (tmp_path / "config.json").write_text(json.dumps({"meta": {"terrain": table}}))
    t = viewer.run_terrain(tmp_path)
    assert len(t.boxes) == 1 and t.boxes[0].size[2] == pytest.approx(0.1)
    (tmp_path / "config.json").write_text(json.dumps({"meta": {}}))
    assert viewer.run_terrain(tmp_path) is None


def test_snapshots_draw_the_terrain_under_the_robot(short_run):
    flat = snapshots.render_frame(short_run.log, width=320, height=240)
    boxed = snapshots.render_frame(short_run.log, width=320, height=240, terrain=box_terrain())
    assert flat.shape == boxed.shape == (240, 320, 3)
    assert (np.abs(flat.astype(int) - boxed.astype(int)).sum(axis=2) > 30).mean() > 0.005
    # a terrain reaching above the view's floor raises the view's top; a gap lowers nothing below 0
    model = experiments.load_model()
    drawing = snapshots._Drawing(model, short_run.log, [0], box_terrain())
    lo, hi = drawing.limits(0)
    assert lo[2] == 0.0 and hi[2] >= 0.6
