"""Presets and mission files: the paper's experiments as data.

A preset is a TOML file shipped in the package (python/spidar/presets/NAME.toml), and a
mission file of one's own has the same form, so a preset can be copied and edited:

    spidar preset-path seamless                       # where the file is
    cp $(spidar preset-path seamless) my_walk.toml    # edit it, then
    spidar run --mission my_walk.toml --out out/      # runs it as the preset would

The file holds, in this order:
- settings, keys as in `spidar run --set` (`duration = 26.0`, `"allocation.w2" = 0.0`, or
  `[gains]` tables). They start from the settings of the preset `scenario = "NAME"` names; a
  file without that line starts from the Scenario's defaults if it has a [preset] table (it is
  a whole preset, as a copy of a shipped one), else from the "mission" preset's (the paper's
  terrestrial and aerial settings: a plain list of phases runs with those);
- `[preset]`: title, kind (which metrics: "flight", "leg_lift", "walk", "mission"),
  figures ("aerial", "leg_lift", "walk", "thrust"; the phases and snapshots always) and
  snapshots (which moments to draw: "transformation", "start_middle_end", "leg_lift",
  "gait", "phases");
- `[parameters]`: the file's own knobs, set like settings (`--set lift_hold=10`); a phase field
  written "$name" (or an expression such as "$lift_start - $load_transfer_time", with + - * /,
  parentheses, min and max) takes its value from them;
- `[paper]`: the paper's numbers, written beside ours in metrics.json;
- `[[phases]]`: the mission (spidar.missions), one table per phase;
- `[terrain]`: the ground (spidar.terrain: the plane, boxes, slopes, stairs, stepping stones,
  rough ground, heightfields), checked when the file is read.
"""
import ast
import difflib
import re
from dataclasses import dataclass, field
from pathlib import Path

try:  # Python >= 3.11
    import tomllib
except ModuleNotFoundError:  # pragma: no cover - older Pythons
    import tomli as tomllib

from . import settings, terrain

PRESET_DIR = Path(__file__).resolve().parent / "presets"
# The tables and keys of a file that are not settings.
RESERVED = ("scenario", "preset", "parameters", "paper", "phases", "terrain")
KINDS = ("flight", "leg_lift", "walk", "mission")
FIGURES = ("aerial", "leg_lift", "walk", "thrust")
SNAPSHOTS = ("transformation", "start_middle_end", "leg_lift", "gait", "phases")
MISSION = "mission"  # the preset a mission of one's own starts from


@dataclass
class Preset:
    """A preset or mission file, as read (settings checked, phases as written)."""
    name: str
    path: Path = None
    settings: dict = field(default_factory=dict)      # the file's settings (checked when a run resolves them)
    parameters: dict = field(default_factory=dict)    # name -> default
    phases: list = None                               # tables ("$" references unresolved); None: none
    kind: str = MISSION
    title: str = ""
    figures: list = field(default_factory=lambda: ["thrust"])
    snapshots: str = "phases"
    paper: dict = field(default_factory=dict)
    base: str = None                                  # `scenario = "NAME"`: the preset it starts from
    standalone: bool = False                          # a [preset] table: a whole preset
    terrain: dict = None                              # [terrain] (spidar.terrain; files read), None: the plane

    def meta(self):
        """What a run takes from the file besides its settings and phases (JSON-ready)."""
        return {"kind": self.kind, "title": self.title, "figures": list(self.figures), "snapshots": self.snapshots,
                "paper": self.paper, "parameters": self.parameters, "standalone": self.standalone,
                "terrain": self.terrain}


def available():
    """Names of the shipped presets (`mission` is the settings a mission of one's own starts from)."""
    return sorted(p.stem for p in PRESET_DIR.glob("*.toml"))


def preset_path(name):
    """The TOML file of a shipped preset."""
    path = PRESET_DIR / f"{name}.toml"
    if not path.is_file():
        near = difflib.get_close_matches(str(name), available(), n=3, cutoff=0.5)
        hint = f"; did you mean {', '.join(near)}?" if near else f"; known: {', '.join(available())}"
        raise ValueError(f"unknown scenario {name!r}{hint}")
    return path


_CACHE = {}


def load(name):
    """A shipped preset by name (read once)."""
    if name not in _CACHE:
        _CACHE[name] = read(preset_path(name), name)
    return _CACHE[name]


def _choice(path, key, value, allowed):
    if value not in allowed:
        raise ValueError(f"{path}: [preset] {key} = {value!r} must be one of {', '.join(allowed)}")
    return value


def read(path, name=None):
    """A Preset from a TOML file (a preset or a mission of one's own). Raises ValueError naming
    the file and what is wrong (a TOML error with its line, an unknown setting, a bad phase)."""
    path = Path(path)
    try:
        data = tomllib.loads(path.read_text())
    except FileNotFoundError:
        raise FileNotFoundError(f"file {path} does not exist") from None
    except tomllib.TOMLDecodeError as err:
        raise ValueError(f"{path}: {err}") from None
    except (OSError, UnicodeDecodeError) as err:
        raise ValueError(f"{path}: cannot be read ({err})") from None
    standalone = "preset" in data
    meta = data.pop("preset", {}) or {}
    parameters = settings.flatten_tables(data.pop("parameters", {}) or {})
    paper = data.pop("paper", {}) or {}
    phases = data.pop("phases", None)
    base = data.pop("scenario", None)
    terrain_table = data.pop("terrain", None)
    try:
        if base is not None and not isinstance(base, str):
            raise ValueError(f"scenario = {base!r} must name a preset ({', '.join(available())})")
        for key in parameters:
            if key in settings.known_keys():
                raise ValueError(f"[parameters] {key}: a setting of that name exists; name the parameter otherwise")
        flat = settings.flatten_tables(data)
        unknown = sorted(set(meta) - {"title", "kind", "figures", "snapshots"})
        if unknown:
            raise ValueError(f"[preset] has unknown key(s) {', '.join(unknown)}; known: title, kind, figures, snapshots")
        if phases is not None:
            if not isinstance(phases, list) or not all(isinstance(p, dict) for p in phases):
                raise ValueError("phases must be [[phases]] tables")
            from . import missions

            missions.from_tables(resolve(phases, parameters))  # checked now: types, fields, values
    except ValueError as err:
        raise ValueError(f"{path}: {err}") from None
    if terrain_table is not None:  # checked now; kept with its heightfield files read
        terrain_table = terrain.to_table(terrain.from_table(terrain_table, str(path), path.parent))
    kind = _choice(path, "kind", meta.get("kind", MISSION), KINDS)
    figures = list(meta.get("figures", ["thrust"]))
    for f in figures:
        _choice(path, "figures", f, FIGURES)
    snapshots = _choice(path, "snapshots", meta.get("snapshots", "phases"), SNAPSHOTS)
    return Preset(name or str(path), path, flat, parameters, phases, kind, meta.get("title", name or path.stem),
                  figures, snapshots, paper, base, standalone, terrain_table)


# ---------------------------------------------------------------------------------------
# "$name" references in the phases' tables
# ---------------------------------------------------------------------------------------

_REFERENCE = re.compile(r"\$([A-Za-z_][A-Za-z0-9_.]*)")
_OPERATORS = {ast.Add: lambda a, b: a + b, ast.Sub: lambda a, b: a - b, ast.Mult: lambda a, b: a * b,
              ast.Div: lambda a, b: a / b}
_FUNCTIONS = {"max": max, "min": min}


def evaluate(text, parameters):
    """The value of a field written with "$name" references: the parameter's value itself for a
    lone reference, else the arithmetic expression's. Raises ValueError naming what is wrong."""
    lone = _REFERENCE.fullmatch(text.strip())
    names = {}

    def name_of(match):
        key = match.group(1)
        if key not in parameters:
            near = difflib.get_close_matches(key, list(parameters), n=3, cutoff=0.5)
            hint = f"; did you mean {', '.join(near)}?" if near else f"; parameters: {', '.join(parameters) or 'none'}"
            raise ValueError(f"{text!r}: no parameter '{key}'{hint}")
        names.setdefault(key, f"_p{len(names)}")
        return names[key]

    expression = _REFERENCE.sub(name_of, text)
    if lone:
        return parameters[lone.group(1)]
    values = {alias: parameters[key] for key, alias in names.items()}

    def value(node):
        if isinstance(node, ast.Constant) and isinstance(node.value, (int, float)) and not isinstance(node.value, bool):
            return node.value
        if isinstance(node, ast.Name) and node.id in values:
            return values[node.id]
        if isinstance(node, ast.BinOp) and type(node.op) in _OPERATORS:
            return _OPERATORS[type(node.op)](value(node.left), value(node.right))
        if isinstance(node, ast.UnaryOp) and isinstance(node.op, (ast.USub, ast.UAdd)):
            v = value(node.operand)
            return -v if isinstance(node.op, ast.USub) else v
        if isinstance(node, ast.Call) and isinstance(node.func, ast.Name) and node.func.id in _FUNCTIONS \
                and not node.keywords:
            return _FUNCTIONS[node.func.id](*(value(a) for a in node.args))
        raise ValueError(f"{text!r}: only numbers, $parameters, + - * /, parentheses, min and max are allowed")

    try:
        return value(ast.parse(expression.strip(), mode="eval").body)
    except SyntaxError:
        raise ValueError(f"{text!r} is not an expression of $parameters") from None
    except ZeroDivisionError:
        raise ValueError(f"{text!r}: division by zero") from None


def _resolve_value(value, parameters):
    if isinstance(value, str) and "$" in value:
        return evaluate(value, parameters)
    if isinstance(value, list):
        return [_resolve_value(v, parameters) for v in value]
    return value


def resolve(tables, parameters):
    """The tables with every "$" reference replaced by its value. Raises ValueError naming the
    phase and field."""
    out = []
    for i, table in enumerate(tables):
        if not isinstance(table, dict):  # a phase object (a Control phase with its callable)
            out.append(table)
            continue
        resolved = {}
        for key, value in table.items():
            try:
                resolved[key] = _resolve_value(value, parameters)
            except ValueError as err:
                raise ValueError(f"mission[{i}] {table.get('type')}.{key} = {err}") from None
        out.append(resolved)
    return out
