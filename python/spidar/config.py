"""Run configuration: what a run is made of, resolved in one order, saved beside every result
so that any run can be reproduced.

    cfg = spidar.config.resolve("hover", toml="gains.toml", pairs=["gains.kf_p=[4,4,3]"])
    result = spidar.config.run(cfg)                 # an experiments.RunResult
    spidar.config.save(cfg, "out/")                 # out/config.json (+ seed, URDF hash, version)
    again = spidar.config.rerun("out/config.json")  # the same metrics, bit for bit

The order (each later one wins; `spidar run`, `spidar sweep`, `spidar tune`, experiments.run
and hardware validation all resolve through `resolve`):

    the preset's file < the profile < the mission file's settings < the TOML config file
                      < overrides (a dict) < key=value pairs

Keys are settings (spidar.settings: "duration", "sim.rotor_noise", "gains.kf_p.2"), the
parameters of the preset or mission file that runs ("lift_hold"; spidar.presets), or a phase's
field ("phases.<i>.<field>"). `Config.plan()` turns a config into what runs: the Scenario, the
phases' tables, the metrics' kind and the figures; it is built once per config.
"""
import hashlib
import json
import math
import platform
import re
import sys
import warnings
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from . import _core, missions, presets, profiles, settings, terrain
from .settings import (PHASE_PREFIX, apply, check_value, flatten, known_enum_names, known_keys,  # noqa: F401
                       normalize, parse_pairs, parse_value, reference_value)

CONFIG_FILE = "config.json"
FORMAT = 2
MISSION = presets.MISSION
# Metrics that measure the computer, not the robot: they differ between identical runs.
TIMING_METRICS = ("wall_time_s", "real_time_factor", "allocation_time_fraction")


def read_toml(path):
    """(scenario name or None, settings, mission tables or None) of a TOML file (see
    spidar.presets for its form; the settings as written, checked when a run resolves them)."""
    p = presets.read(path)
    return p.base, dict(p.settings), p.phases


def load_overrides(path, scenario=None):
    """The checked settings of a TOML file of settings only (a config or a profile), with the
    parameters of preset `scenario` among its keys; a file with [[phases]] is a mission and is
    refused (give it as the mission)."""
    parameters = presets.load(scenario).parameters if scenario else None
    return profiles.settings_file(path, parameters=parameters)


# ---------------------------------------------------------------------------------------
# A configuration and what runs
# ---------------------------------------------------------------------------------------

@dataclass
class RunPlan:
    """What a config runs: built once (Config.plan)."""
    name: str                 # the preset (or "mission")
    scenario: object          # spidar._core.Scenario
    tables: list              # the phases, "$" references resolved
    parameters: dict          # the parameters' values
    meta: dict                # kind, title, figures, snapshots, paper, parameters (as written)
    preset_mission: bool      # the preset's own phases
    sources: list = None      # the phases' tables as written ("$" references)

    @property
    def kind(self):
        return self.meta["kind"]

    def phases(self):
        return self.checked(missions.from_tables, self.tables)

    def checked(self, fn, *args):
        """fn(*args), a refused phase field traced back to the parameters it was written with."""
        try:
            return fn(*args)
        except ValueError as err:
            found = re.match(r"mission\[(\d+)\] \w+: (?:\w+\.)?(\w+) = ", str(err))
            if found and self.sources:
                index, name = int(found.group(1)), found.group(2)
                raw = self.sources[index].get(name) if index < len(self.sources) and \
                    isinstance(self.sources[index], dict) else None
                if isinstance(raw, str) and "$" in raw:
                    names = ", ".join(f"{k} = {v!r}" for k, v in self.parameters.items() if f"${k}" in raw)
                    raise type(err)(f"{err} (the phase's {name} is {raw!r}: {names})") from None
            raise


def _mission_meta(meta=None):
    out = presets.Preset(MISSION).meta()
    out.update(meta or {})
    return out


@dataclass
class Config:
    """A preset's name and the checked overrides (settings, parameters, phase fields) in the
    order they were applied; the mission's tables (None: the preset's own phases) and what its
    file said besides (meta: kind, title, figures, snapshots, paper, parameters)."""
    scenario: str
    overrides: dict = field(default_factory=dict)
    urdf: str = None
    mission: list = None
    meta: dict = None
    terrain: dict = None  # a [terrain] table in place of the preset's or the mission's ground
    _plan: RunPlan = field(default=None, repr=False, compare=False)

    def preset(self):
        return presets.load(self.scenario)

    def parameters(self):
        """{name: default} of the parameters of the phases that run."""
        meta = self.preset().meta() if self.mission is None else _mission_meta(self.meta)
        return dict(meta["parameters"])

    def plan(self):
        """The Scenario, the resolved phases and what the run reports (built once)."""
        if self._plan is None:
            self._plan = self._build()
        return self._plan

    def _build(self):
        preset = self.preset()
        own = self.mission is None
        meta = preset.meta() if own else _mission_meta(self.meta)
        if self.terrain is not None:
            meta = {**meta, "terrain": self.terrain}
        parameters = dict(meta["parameters"])
        values, phase_keys, setting_keys = dict(parameters), {}, {}
        for key, value in self.overrides.items():
            if key.startswith(PHASE_PREFIX):
                phase_keys[key] = value
            elif key in parameters:
                values[key] = value
            else:
                setting_keys[key] = value
        sc = _core.Scenario()
        if own or not meta.get("standalone"):  # a whole preset's file starts from the defaults
            apply(sc, normalize(preset.settings))
        apply(sc, setting_keys)
        if meta.get("terrain"):
            sc.terrain = terrain.from_table(meta["terrain"], "[terrain]")
        tables = preset.phases if own else self.mission
        if tables is None:
            raise ValueError(f"the {self.scenario} preset has no phases of its own: give a mission "
                             f"(a list of phases or a TOML file with [[phases]])")
        sources = tables
        tables = presets.resolve(tables, values)
        for key, value in phase_keys.items():
            tables = missions.set_field(tables, key, value)
        return RunPlan(self.scenario, sc, tables, values, meta, bool(own or meta.get("preset_mission")), sources)

    def build(self):
        """The `spidar._core.Scenario` of this config."""
        return self.plan().scenario

    def mission_tables(self):
        """The phases' tables that run ("$" references resolved, phase keys set)."""
        return self.plan().tables

    def value(self, key):
        """The value a setting or parameter key (a vector's component key too) has in this run."""
        plan = self.plan()
        if key in plan.parameters:
            return settings.plain(plan.parameters[key])
        base, index = settings.split_component(key, known_keys())
        if base not in known_keys():
            raise settings.unknown(key, known_keys(), f" (nor a parameter: {', '.join(plan.parameters) or 'none'})")
        value = settings.plain(settings.raw(plan.scenario, base))
        return value if index is None else value[index]

    def resolved(self):
        """Every setting and parameter after the overrides (what `save` writes)."""
        plan = self.plan()
        return {**flatten(plan.scenario), **{k: settings.plain(v) for k, v in plan.parameters.items()}}


def _layer(values, parameters, source=None):
    try:
        return normalize(values, parameters)
    except ValueError as err:
        raise ValueError(f"{source}: {err}" if source else str(err)) from None


def _terrain_table(ground):
    """The checked [terrain] table of `ground`: a TOML file that holds only a [terrain] table, a
    table (dict) or a `_core.Terrain`."""
    if isinstance(ground, (str, Path)):
        tfile = presets.read(ground)
        others = sorted(tfile.settings) + (["[[phases]]"] if tfile.phases is not None else [])
        if others:
            raise ValueError(f"{ground}: a terrain file holds only a [terrain] table; it also has {', '.join(others)}")
        if tfile.terrain is None:
            raise ValueError(f"{ground}: no [terrain] table (e.g. [[terrain.boxes]] or [[terrain.rough]])")
        return tfile.terrain
    if isinstance(ground, _core.Terrain):
        return terrain.to_table(ground)
    return terrain.to_table(terrain.from_table(ground, "terrain"))


def resolve(scenario=None, toml=None, overrides=None, pairs=None, urdf=None, mission=None, profile=None,
            terrain=None):
    """The config of `scenario` (a preset's name; default: the mission file's `scenario`, else
    "mission" with a mission, else the TOML file's). `mission`: phases, tables, or a TOML file
    with [[phases]] (its settings, parameters, kind and paper numbers come with it); `profile`: a
    shipped profile's name or a TOML file of settings, or several (a list, or names joined by
    commas: "hardware,authors"), each later one winning; `toml`: a TOML file of settings (its
    [[phases]], if any, run as the mission); `overrides`: a dict; `pairs`: "key=value" strings;
    `terrain`: the ground in place of the preset's or the mission's (a TOML file holding a
    [terrain] table, a table or a `_core.Terrain`).
    Unknown keys and wrong types raise ValueError naming the key and where it came from."""
    file_layers = []
    meta = None
    tables = None
    if isinstance(mission, (str, Path)):
        mfile = presets.read(mission)
        if mfile.phases is None:
            raise ValueError(f"{mission}: no [[phases]] tables (a mission file lists its phases)")
        tables, meta = mfile.phases, mfile.meta()
        meta["standalone"] = meta["standalone"] and scenario is None and mfile.base is None
        scenario = scenario or mfile.base
        file_layers.append((mfile.settings, str(mission)))
    elif mission is not None:
        # Tables, except a Control phase: its callable cannot be written in one.
        tables = [p if isinstance(p, _core.Control) else missions.to_tables([p])[0] for p in missions.from_tables(mission)]
    if toml is not None:
        tfile = presets.read(toml)
        if tfile.phases is not None and tables is None:
            tables, meta = tfile.phases, tfile.meta()
            meta["standalone"] = meta["standalone"] and scenario is None and tfile.base is None
        scenario = scenario or tfile.base
        file_layers.append((tfile.settings, str(toml)))
    if scenario is None:
        scenario = MISSION if tables is not None else None
    if scenario is None:
        raise ValueError(f"name a scenario ({', '.join(p for p in presets.available() if p != MISSION)}) "
                         f"or give a mission")
    presets.preset_path(scenario)  # unknown names refused with the known ones
    cfg = Config(scenario, {}, str(urdf) if urdf else None, tables, meta,
                 None if terrain is None else _terrain_table(terrain))
    parameters = cfg.parameters()
    merged = {}
    for name in profiles.names(profile):
        merged.update(_layer(profiles.load_profile(name), parameters, f"profile {name}"))
    for values, source in file_layers:
        merged.update(_layer(values, parameters, source))
    merged.update(_layer(overrides, parameters))
    merged.update(_layer(parse_pairs(pairs), parameters))
    cfg.overrides = merged
    cfg.plan()  # every key and phase checked now
    return cfg


def run(config, model=None, stream=None, chunk_time=60.0, on_tick=None, on_chunk=None):
    """Run a Config (an `experiments.RunResult`: log dict, metrics); `stream`: a Parquet file the
    log goes to instead of memory (experiments.run)."""
    from . import load_model, runs

    model = model or load_model(config.urdf)
    return runs.execute(config.plan(), model, on_tick=on_tick, stream=stream, chunk_time=chunk_time,
                        on_chunk=on_chunk, settings={k: repr(v) for k, v in config.overrides.items()})


# ---------------------------------------------------------------------------------------
# TOML and tables
# ---------------------------------------------------------------------------------------

def _toml_value(value):
    if isinstance(value, dict):
        return "{ " + ", ".join(f"{k} = {_toml_value(v)}" for k, v in value.items()) + " }"
    if isinstance(value, (list, tuple)) and value and isinstance(value[0], dict):
        return "[" + ", ".join(_toml_value(v) for v in value) + "]"
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, float):
        if math.isnan(value):
            return "nan"
        if math.isinf(value):
            return "inf" if value > 0 else "-inf"
        return repr(value)
    if isinstance(value, (list, tuple)):  # numbers, or lists of them (waypoints)
        return "[" + ", ".join(_toml_value(v if isinstance(v, (list, tuple, str, bool)) else float(v))
                               for v in value) + "]"
    if isinstance(value, str):
        return json.dumps(value)
    return str(value)


def _quoted(key):
    return json.dumps(key) if "." in key else key


def to_toml(config, full=False):
    """A TOML text that `resolve(toml=...)` reads back to the same run: the overridden settings
    (every setting with `full=True`) and the phases that run (the parameters' values in them)."""
    plan = config.plan()
    if full:
        values = flatten(plan.scenario)
    else:
        values = {}
        keys = known_keys()
        for key in config.overrides:
            if key.startswith(PHASE_PREFIX):
                continue  # set in the phases' tables below
            base, _ = settings.split_component(key, keys)
            if base in keys:  # parameters are in the phases' tables
                values[base] = settings.plain(settings.raw(plan.scenario, base))
    lines = [f"# spidar {config.scenario} configuration", f"scenario = {json.dumps(config.scenario)}", ""]
    lines += [f"{_quoted(key)} = {_toml_value(value)}" for key, value in values.items()]
    meta = {k: v for k, v in plan.meta.items() if k in ("title", "kind", "figures", "snapshots")}
    lines += ["", "[preset]"] + [f"{k} = {_toml_value(v)}" for k, v in meta.items()]
    if plan.meta.get("paper"):
        lines += ["", "[paper]"] + [f"{k} = {_toml_value(v)}" for k, v in plan.meta["paper"].items()]
    if plan.meta.get("terrain"):
        ground = plan.meta["terrain"]
        lines += ["", "[terrain]", f"plane = {_toml_value(ground.get('plane', True))}"]
        for kind, items in ground.items():
            for item in items if kind != "plane" else ():
                lines += ["", f"[[terrain.{kind}]]"] + [f"{k} = {_toml_value(v)}" for k, v in item.items()]
    for table in plan.tables:
        lines += ["", "[[phases]]"] + [f"{k} = {_toml_value(v)}" for k, v in table.items()]
    return "\n".join(lines) + "\n"


def log_frame(log):
    """A run's log as a pandas DataFrame indexed by time, one row per logged tick, with the
    columns of a streamed log (spidar.logstream.columns: vector signals split as name_0,
    name_1, ..., names pandas, polars and SQL take unquoted; per-run values left out)."""
    import pandas as pd

    from . import logstream

    return pd.DataFrame(logstream.columns(log)).set_index("time")


# ---------------------------------------------------------------------------------------
# Saving a config beside a result, and running it again
# ---------------------------------------------------------------------------------------

def sha256(path):
    digest = hashlib.sha256()
    with open(path, "rb") as f:
        for block in iter(lambda: f.read(1 << 20), b""):
            digest.update(block)
    return digest.hexdigest()


def record(config):
    """The JSON-ready record of a config: the preset, the overrides, every resolved setting and
    parameter, the phases that ran and what the run reports by, the seed, the URDF's path and
    SHA-256, and the package and library versions."""
    import spidar

    urdf = Path(config.urdf) if config.urdf else spidar.default_urdf()
    plan = config.plan()
    resolved = config.resolved()
    return {
        "format": FORMAT,
        "scenario": config.scenario,
        "overrides": config.overrides,
        "mission": missions.to_tables(plan.phases()),
        "meta": {**plan.meta, "parameters": {k: settings.plain(v) for k, v in plan.parameters.items()},
                 "preset_mission": plan.preset_mission},
        "settings": resolved,
        "seed": resolved["sim.seed"],
        "urdf": str(urdf),
        "urdf_sha256": sha256(urdf),
        "spidar_version": spidar.__version__,
        "python": platform.python_version(),
        "numpy": np.__version__,
    }


def save(config, out_dir, name=CONFIG_FILE):
    """Write `record(config)` to out_dir/config.json; returns the path."""
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    path = out / name
    path.write_text(json.dumps(record(config), indent=2) + "\n")
    return path


def load(path):
    """(Config, record) from a saved config.json (or its directory). The Config sets every saved
    setting and parameter and runs the saved phases, so a later change of a preset does not
    change the run. Warns when the URDF's hash or the package version differ from the saved ones."""
    import spidar

    path = Path(path)
    if path.is_dir():
        path = path / CONFIG_FILE
    saved = json.loads(path.read_text())
    urdf = Path(saved["urdf"])
    if not urdf.is_file():
        urdf = spidar.default_urdf()
    if sha256(urdf) != saved["urdf_sha256"]:
        warnings.warn(f"{path}: the URDF {urdf} differs from the one of the saved run", stacklevel=2)
    if saved.get("spidar_version") != spidar.__version__:
        warnings.warn(f"{path}: saved with spidar {saved.get('spidar_version')}, "
                      f"this is {spidar.__version__}", stacklevel=2)
    meta = saved.get("meta")
    parameters = dict((meta or {}).get("parameters", {}))
    values = {k: v for k, v in saved["settings"].items() if k in known_keys() or k in parameters}
    missing = sorted(set(saved["settings"]) - set(values))
    if missing:
        warnings.warn(f"{path}: settings no longer known, ignored: {', '.join(missing)}", stacklevel=2)
    if saved.get("format", 1) < 2:  # phase keys of the first format, on top of the saved mission
        values.update({k: v for k, v in saved.get("overrides", {}).items() if k.startswith(PHASE_PREFIX)})
    mission = saved.get("mission")
    if meta is not None:
        meta = {**meta, "parameters": {}}  # their values are in the saved settings
        values = {k: v for k, v in values.items() if k not in parameters}
    config = Config(saved["scenario"], normalize(values), str(urdf), mission, meta)
    return config, saved


def rerun(path, model=None):
    """Run a saved config again (an `experiments.RunResult`)."""
    config, _ = load(path)
    return run(config, model)


if __name__ == "__main__":  # python -m spidar.config SCENARIO [key=value ...]: print the config
    cfg = resolve(sys.argv[1] if len(sys.argv) > 1 else "hover", pairs=sys.argv[2:])
    print(to_toml(cfg, full=True), end="")
