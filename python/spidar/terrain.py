"""Terrain as data: the plane, boxes, slopes, stairs, stepping stones, rough ground and
heightfields (`spidar._core.Terrain`), from Python or from a mission file's ``[terrain]``
tables::

    [terrain]
    plane = true

    [[terrain.boxes]]            # a 5 cm step
    position = [0.6, 0.0, 0.0]
    size = [0.6, 1.2, 0.05]

    [[terrain.heightfields]]     # a grayscale image or a .npy array, relative to the file
    file = "hills.png"
    spacing = 0.05
    scale = 0.2

`from_table` builds a Terrain from such a table (every key checked: an unknown key, a wrong
type or a value out of range is a ValueError naming the file, the key and the value);
`to_table` writes one back; `heightfield` makes a TerrainHeightfield from a 2-D array or an
image. The simulation and the planners read the same Terrain (`Simulation(terrain=...)`,
`Simulation.terrain` is its `TerrainMap`).
"""
import difflib
from pathlib import Path

import numpy as np

from . import _core, settings

# The lists of a Terrain and the class of their items.
ELEMENTS = {
    "boxes": _core.TerrainBox,
    "slopes": _core.TerrainSlope,
    "stairs": _core.TerrainStairs,
    "stepping_stones": _core.TerrainSteppingStones,
    "rough": _core.TerrainRough,
    "heightfields": _core.TerrainHeightfield,
}
IMAGE_SUFFIXES = (".png", ".pgm", ".bmp", ".tif", ".tiff", ".jpg", ".jpeg")


def _near(word, words):
    near = difflib.get_close_matches(word, list(words), n=3, cutoff=0.5)
    return f"; did you mean {', '.join(near)}?" if near else f"; known: {', '.join(words)}"


def load_heights(path):
    """A 2-D float array from a .npy file or a grayscale image (values in [0, 1]: 0 black, 1
    white; the image's top row is the grid's last row, so that the image reads as a map seen
    from above with +y up)."""
    path = Path(path)
    if not path.is_file():
        raise FileNotFoundError(f"heightfield file {path} does not exist")
    if path.suffix.lower() == ".npy":
        heights = np.load(path, allow_pickle=False)
    elif path.suffix.lower() in IMAGE_SUFFIXES:
        try:
            from PIL import Image
        except ImportError:  # pragma: no cover - Pillow is a dependency of the plots
            raise ValueError(f"{path}: reading an image needs Pillow (pip install pillow)") from None
        with Image.open(path) as image:
            if image.mode not in ("L", "I;16", "I", "F"):
                image = image.convert("L")
            raw = np.asarray(image)
            full = {"L": 255.0, "I;16": 65535.0}.get(image.mode, max(float(np.max(raw)), 1.0))
        heights = np.flipud(raw.astype(float) / full)
    else:
        raise ValueError(f"{path}: a heightfield file is a .npy array or an image ({', '.join(IMAGE_SUFFIXES)})")
    heights = np.asarray(heights, dtype=float)
    if heights.ndim != 2:
        raise ValueError(f"{path}: a heightfield is a 2-D array, got shape {heights.shape}")
    return heights


def heightfield(heights, spacing, scale=1.0, position=(0.0, 0.0, 0.0), yaw=0.0, friction=1.0):
    """A TerrainHeightfield from `heights`: a 2-D array (row i along the grid's y, column j along
    its x) or the path of a .npy file or a grayscale image (see load_heights), `spacing` metres
    between samples, each value times `scale` metres above position.z."""
    if isinstance(heights, (str, Path)):
        heights = load_heights(heights)
    heights = np.asarray(heights, dtype=float)
    if heights.ndim != 2:
        raise ValueError(f"heightfield: heights must be a 2-D array, got shape {heights.shape}")
    rows, cols = heights.shape
    return _core.TerrainHeightfield(rows=rows, cols=cols, spacing=spacing, scale=scale, position=list(position),
                                    yaw=yaw, friction=friction, heights=heights.ravel())


def _element(cls, kind, index, table, source, base_dir):
    where = f"{source}: terrain.{kind}[{index}]"
    if not isinstance(table, dict):
        raise ValueError(f"{where} must be a table ([[terrain.{kind}]]), got {table!r}")
    fields = cls.fields()
    allowed = list(fields) + (["file"] if kind == "heightfields" else [])
    item = cls()
    table = dict(table)
    if "file" in table and kind == "heightfields":
        name = table.pop("file")
        if not isinstance(name, str):
            raise ValueError(f"{where}.file = {name!r} must be a path (a .npy array or a grayscale image)")
        path = Path(name) if base_dir is None or Path(name).is_absolute() else Path(base_dir) / name
        if "heights" in table or "rows" in table or "cols" in table:
            raise ValueError(f"{where}: give either file or heights with rows and cols, not both")
        try:
            heights = load_heights(path)
        except (ValueError, OSError) as err:
            raise ValueError(f"{where}.file = {name!r}: {err}") from None
        item.rows, item.cols = heights.shape
        item.heights = heights.ravel()
    for key, value in table.items():
        if key not in allowed:
            raise ValueError(f"{where}.{key}: unknown key{_near(key, allowed)}")
        try:
            setattr(item, key, value)
        except (ValueError, TypeError) as err:
            raise ValueError(f"{where}.{key} = {value!r}: {err}") from None
    return item


def from_table(table, source="terrain", base_dir=None):
    """A Terrain from a ``[terrain]`` table (`source` names the file in messages, `base_dir` is
    where heightfield files are looked for). Every key, type and range is checked (ValueError
    naming the file, the key and the value)."""
    if isinstance(table, _core.Terrain):
        return table
    if not isinstance(table, dict):
        raise ValueError(f"{source}: [terrain] must be a table, got {table!r}")
    terrain = _core.Terrain()
    known = ["plane", *ELEMENTS]
    for key, value in table.items():
        if key == "plane":
            if not isinstance(value, bool):
                raise ValueError(f"{source}: terrain.plane = {value!r} must be true or false")
            terrain.plane = value
        elif key in ELEMENTS:
            items = value if isinstance(value, list) else None
            if items is None:
                raise ValueError(f"{source}: terrain.{key} must be a list of tables ([[terrain.{key}]]), got {value!r}")
            setattr(terrain, key, [_element(ELEMENTS[key], key, i, t, source, base_dir) for i, t in enumerate(items)])
        else:
            raise ValueError(f"{source}: terrain.{key}: unknown key{_near(key, known)}")
    try:
        terrain.validate()
    except ValueError as err:
        raise ValueError(f"{source}: {err}") from None
    return terrain


def to_table(terrain):
    """The ``[terrain]`` table of a Terrain (JSON- and TOML-ready; heightfields with their
    heights inline). from_table(to_table(t)) rebuilds t."""
    out = {"plane": bool(terrain.plane)}
    for kind, cls in ELEMENTS.items():
        items = getattr(terrain, kind)
        if items:
            out[kind] = [{name: settings.plain(getattr(item, name)) for name in cls.fields()} for item in items]
    return out
