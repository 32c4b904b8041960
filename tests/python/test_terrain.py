"""Terrain from Python and from a mission file's [terrain] tables: built, checked (errors name
the file, the key and the value), read by the map the same as by the Bullet world, written back."""
import json
import math

import numpy as np
import pytest

import spidar
from spidar import _core, config, presets
from spidar import terrain as T


@pytest.fixture(scope="module")
def model():
    return _core.RobotModel(str(spidar.default_urdf()))


def test_default_is_the_plane(model):
    sim = _core.Simulation(model)
    assert sim.terrain.flat
    assert sim.terrain.height(2.0, -1.0) == 0.0
    assert sim.cast_terrain_ray([0.5, 0.5, 1.0], [0.5, 0.5, -1.0])[0][2] == pytest.approx(0.0, abs=1e-12)


def test_heightfield_from_an_array_matches_the_ray_test(model):
    rng = np.random.default_rng(0)
    heights = rng.uniform(0.0, 1.0, (9, 13))
    hf = T.heightfield(heights, spacing=0.1, scale=0.05, position=(1.0, -0.5, 0.02), yaw=0.4)
    assert (hf.rows, hf.cols) == (9, 13)
    sim = _core.Simulation(model, None, _core.Terrain(heightfields=[hf]))
    # The sample of row 4, column 6 (the grid's centre) at position.z + scale * value.
    assert sim.terrain.height(1.0, -0.5) == pytest.approx(0.02 + 0.05 * heights[4, 6], abs=1e-12)
    for x, y in rng.uniform([0.5, -1.0], [1.5, 0.0], (200, 2)):
        hit = sim.cast_terrain_ray([x, y, 1.0], [x, y, -1.0])
        assert hit is not None
        assert hit[0][2] == pytest.approx(sim.terrain.height(x, y), abs=1e-6)
    xs = np.linspace(0.5, 1.5, 5)
    assert np.allclose(sim.terrain.heights(xs, np.full(5, -0.5)), [sim.terrain.height(x, -0.5) for x in xs])


def test_heightfield_from_an_image(tmp_path):
    from PIL import Image

    pixels = np.zeros((4, 6), dtype=np.uint8)
    pixels[0, :] = 255                      # the image's top row: the grid's last row (+y)
    Image.fromarray(pixels, mode="L").save(tmp_path / "ridge.png")
    hf = T.heightfield(tmp_path / "ridge.png", spacing=0.1, scale=0.2)
    grid = np.asarray(hf.heights).reshape(hf.rows, hf.cols)
    assert grid[-1].tolist() == [1.0] * 6 and grid[0].tolist() == [0.0] * 6
    m = _core.TerrainMap(_core.Terrain(heightfields=[hf]))
    assert m.height(0.0, 0.15) == pytest.approx(0.2)


def test_elements_from_python_and_the_map(model):
    t = _core.Terrain(boxes=[_core.TerrainBox(position=[0.8, 0, 0], size=[0.4, 1.0, 0.05])],
                      slopes=[_core.TerrainSlope(start=[-2, 0, 0], angle=math.radians(10), length=1.0)],
                      stairs=[_core.TerrainStairs(start=[0, 2, 0], yaw=math.pi / 2, steps=3, rise=0.1, run=0.3)])
    m = _core.TerrainMap(t)
    assert m.height(0.8, 0.0) == pytest.approx(0.05)
    assert m.element_at(0.8, 0.0) == "boxes[0]"
    assert m.height(-1.5, 0.0) == pytest.approx(0.5 * math.tan(math.radians(10)))
    assert m.normal(-1.5, 0.0) == pytest.approx([-math.sin(math.radians(10)), 0, math.cos(math.radians(10))])
    assert m.height(0.0, 2.0 + 0.75) == pytest.approx(0.3)
    assert m.names == ["boxes[0]", "slopes[0]", "stairs[0]"]


def test_bad_values_are_refused_naming_the_key():
    with pytest.raises(ValueError, match=r"terrain\.boxes\[0\]\.size = \[0.4 -1 0.05\] m must be > 0"):
        _core.Terrain(boxes=[_core.TerrainBox(size=[0.4, -1.0, 0.05])]).validate()
    with pytest.raises(ValueError, match=r"heights has 4 values; rows x cols = 3 x 2 needs 6"):
        _core.TerrainMap(_core.Terrain(heightfields=[_core.TerrainHeightfield(rows=3)]))
    with pytest.raises(ValueError, match="TerrainBox has no field 'sise'"):
        _core.TerrainBox(sise=[1, 1, 1])


MISSION = """
[terrain]
plane = true

[[terrain.boxes]]
position = [0.6, 0.0, 0.0]
size = [0.6, 1.2, 0.05]

[[terrain.rough]]
position = [-1.5, 0.0, 0.0]
amplitude = 0.01
seed = 3

[[terrain.heightfields]]
file = "bump.npy"
spacing = 0.1
scale = 0.1
position = [0.0, 2.0, 0.0]

[[phases]]
type = "Stand"
duration = 0.1
"""


def _write(tmp_path, text):
    np.save(tmp_path / "bump.npy", np.array([[0.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 0.0]]))
    path = tmp_path / "m.toml"
    path.write_text(text)
    return path


def test_mission_file_terrain_reaches_the_scenario(tmp_path):
    path = _write(tmp_path, MISSION)
    cfg = config.resolve(mission=path)
    sc = cfg.build()
    m = _core.TerrainMap(sc.terrain)
    assert m.height(0.6, 0.0) == pytest.approx(0.05)
    assert m.height(0.0, 2.0) == pytest.approx(0.1)    # the .npy's centre, read relative to the file
    assert m.element_at(-1.5, 0.0) == "rough[0]"
    # Written back and read again: the same ground.
    again = tmp_path / "again.toml"
    again.write_text(config.to_toml(cfg))
    m2 = _core.TerrainMap(config.resolve(mission=again).build().terrain)
    for x, y in [(0.6, 0.0), (0.0, 2.0), (-1.4, 0.1), (-1.7, -0.3)]:
        assert m2.height(x, y) == m.height(x, y)
    # And in the saved record (config.json) that a rerun loads.
    saved = config.save(cfg, tmp_path / "out")
    loaded, _ = config.load(saved)
    assert _core.TerrainMap(loaded.build().terrain).height(0.0, 2.0) == pytest.approx(0.1)


@pytest.mark.parametrize("edit, message", [
    (("size = [0.6, 1.2, 0.05]", "size = [0.6, -1.2, 0.05]"), r"terrain\.boxes\[0\]\.size = \[0.6 -1.2 0.05\] m must be > 0"),
    (("size = [0.6, 1.2, 0.05]", "sise = [0.6, 1.2, 0.05]"), r"terrain\.boxes\[0\]\.sise: unknown key; did you mean size"),
    (("amplitude = 0.01", "amplitude = \"big\""), r"terrain\.rough\[0\]\.amplitude = 'big'"),
    (("plane = true", "plane = 1"), r"terrain\.plane = 1 must be true or false"),
    (("plane = true", "plane = true\nhills = 3"), r"terrain\.hills: unknown key"),
    (("file = \"bump.npy\"", "file = \"none.npy\""), r"terrain\.heightfields\[0\]\.file = 'none.npy'.*does not exist"),
])
def test_mission_file_terrain_errors_name_file_key_and_value(tmp_path, edit, message):
    path = _write(tmp_path, MISSION.replace(*edit))
    with pytest.raises(ValueError, match=message) as err:
        presets.read(path)
    assert str(path) in str(err.value)


def test_loop_starts_standing_on_a_platform(model):
    """A ground start on a 5 cm platform: the loop sets the feet on it and stands 5 cm higher
    than on the plane, the feet loaded as on the plane."""
    def stand(terrain=None):
        sc = _core.Scenario()
        sc.duration = 0.3
        sc.preroll_time = 0.3
        if terrain is not None:
            sc.terrain = terrain
        loop = _core.ClosedLoop(model, sc, [_core.Stand(duration=0.3)])
        loop.run()
        return loop.state.base_position, np.asarray(loop.log()["contact_normal"])[-1]

    plane, plane_normal = stand()
    high, normal = stand(_core.Terrain(boxes=[_core.TerrainBox(size=[2.0, 2.0, 0.05])]))
    assert high[2] - plane[2] == pytest.approx(0.05, abs=1e-3)
    assert np.allclose(normal, plane_normal, atol=0.5)
    assert normal.sum() == pytest.approx(plane_normal.sum(), rel=0.01)


def test_walk_steps_the_front_feet_onto_a_step(model):
    """One creeping-gait cycle (the walk preset's settings) toward a 3 cm step 8 cm ahead of the
    front feet: the footholds take the step's height from the map, so the front feet land on
    it, the rear ones stay on the floor, the torso rises by the mean foothold change (1.5 cm)
    and stays level; the cycle completes."""
    cfg = config.resolve("walk", overrides={"gait.cycles": 1, "settle_time": 1.0})
    sc = cfg.build()
    start = model.compute(_core.RobotState(np.zeros(3), [0, 0, 0, 1], _core.standing_pose(model, sc),
                                           np.zeros(model.num_rotors), np.zeros(model.num_rotors)))
    front_x = start.contact_position_world[:, 0].max()
    sc.terrain = _core.Terrain(boxes=[_core.TerrainBox(position=[front_x + 0.08 + 0.5, 0, 0], size=[1.0, 2.0, 0.03])])
    loop = _core.ClosedLoop(model, sc, cfg.plan().phases())
    loop.run()
    log = loop.log()
    assert np.asarray(log["gait_cycle"]).max() == 1
    feet = model.compute(loop.state.robot_state()).contact_position_world
    front = feet[:, 0] > 0
    assert np.allclose(feet[front, 2], 0.03, atol=2e-3) and np.allclose(feet[~front, 2], 0.0, atol=2e-3)
    ground_start = np.asarray(log["base_position"])[0, 2]
    assert loop.state.base_position[2] - ground_start == pytest.approx(0.015, abs=3e-3)
    assert np.degrees(np.abs(np.asarray(log["base_rpy"])[:, :2])).max() < 5.0


def test_the_command_line_takes_the_ground_from_a_terrain_file(tmp_path):
    from spidar import cli

    ground = tmp_path / "platform.toml"
    ground.write_text("[[terrain.boxes]]  # a 5 cm platform under the whole robot\nsize = [3.0, 3.0, 0.05]\n")
    for name, extra in (("plane", []), ("platform", ["--terrain", str(ground)])):
        assert cli.main(["run", "walk", "--duration", "1", "--no-figures", "--out", str(tmp_path / name)] + extra) == 0
    z = {name: np.load(tmp_path / name / "log.npz")["base_position"][-1, 2] for name in ("plane", "platform")}
    assert z["platform"] - z["plane"] == pytest.approx(0.05, abs=1e-3)  # standing on it
    saved = json.loads((tmp_path / "platform" / "config.json").read_text())["meta"]["terrain"]
    assert saved["boxes"][0]["size"] == [3.0, 3.0, 0.05]
    # The same from Python, as a table; a file with more than a [terrain] table, or none, is refused.
    cfg = config.resolve("walk", terrain={"boxes": [{"size": [3.0, 3.0, 0.05]}]})
    assert cfg.build().terrain.boxes[0].size[2] == 0.05
    mixed = tmp_path / "mixed.toml"
    mixed.write_text("duration = 3.0\n" + ground.read_text())
    with pytest.raises(ValueError, match="holds only a \\[terrain\\] table; it also has duration"):
        config.resolve("walk", terrain=mixed)
    bare = tmp_path / "bare.toml"
    bare.write_text("")
    with pytest.raises(ValueError, match="no \\[terrain\\] table"):
        config.resolve("walk", terrain=bare)
    with pytest.raises(SystemExit, match="no \\[terrain\\] table"):
        cli.main(["run", "walk", "--terrain", str(bare), "--out", str(tmp_path / "x")])
