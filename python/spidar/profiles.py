"""Named sets of settings shipped with the package (python/spidar/profiles/NAME.toml).

    overrides = spidar.profiles.load_profile("hardware")
    result = spidar.experiments.run("aerial_transformation", **overrides)
    both = spidar.profiles.load_profiles(["hardware", "authors"])  # later ones win

Shipped: `hardware` (the real robot's hardware simulated) and `authors` (the authors' controller
where it differs from ours; composable with `hardware`).

A profile is a flat TOML table of dotted setting keys (`"sim.servo_model" = true`), each with
the source of its value in a comment; `load_profile` checks every key and value as `spidar run
--config` does. A profile holds settings only: a file with [[phases]] is a mission.
"""
from pathlib import Path

from . import presets, settings

PROFILE_DIR = Path(__file__).resolve().parent / "profiles"


def available():
    """Names of the shipped profiles."""
    return sorted(p.stem for p in PROFILE_DIR.glob("*.toml"))


def profile_path(name_or_path):
    """The TOML file of a shipped profile's name, or the path itself if it names a file."""
    text = str(name_or_path)
    if not text.strip():
        raise ValueError(f"profile {name_or_path!r} is empty: give a shipped profile "
                         f"({', '.join(available()) or 'none'}) or a TOML file")
    path = Path(name_or_path)
    if path.suffix == ".toml" or path.is_file():
        if not path.is_file():
            raise ValueError(f"profile file '{path}' does not exist")
        return path
    shipped = PROFILE_DIR / f"{name_or_path}.toml"
    if not shipped.is_file():
        raise ValueError(f"unknown profile '{name_or_path}'; shipped: {', '.join(available()) or 'none'}")
    return shipped


def settings_file(path, what="settings file", parameters=None):
    """The checked settings of a TOML file of settings only (keys: settings, or the given
    preset `parameters`); a mission file is refused."""
    p = presets.read(path)
    if p.phases is not None:
        raise ValueError(f"{path}: a {what} holds settings only, but this one has [[phases]]: "
                         f"run it with --mission (experiments.run(mission=...))")
    extra = [k for k in ("parameters", "paper") if getattr(p, k)]
    if extra:
        raise ValueError(f"{path}: a {what} holds settings only, but this one has [{extra[0]}]")
    try:
        return settings.normalize(p.settings, parameters)
    except ValueError as err:
        raise ValueError(f"{path}: {err}") from None


def names(profile):
    """The profiles of `profile` in the order they apply: None (none), a name or path, names
    joined by commas ("hardware,authors"), or a list of those."""
    if profile is None:
        return []
    items = [profile] if isinstance(profile, (str, Path)) else list(profile)
    out = []
    for item in items:
        out += [part.strip() for part in str(item).split(",")] if isinstance(item, str) else [item]
    return out


def load_profile(name_or_path):
    """The checked overrides {dotted key: value} of a profile (a shipped name or a TOML path)."""
    return settings_file(profile_path(name_or_path), "profile")


def load_profiles(profile):
    """The merged overrides of several profiles (see names()), each later one winning."""
    merged = {}
    for name in names(profile):
        merged.update(load_profile(name))
    return merged


PRIOR_SHAPES = ("uniform", "loguniform")


def priors_path(name="hardware"):
    """The distributions file of a shipped profile (profiles/priors/NAME.toml)."""
    path = PROFILE_DIR / "priors" / f"{name}.toml"
    if not path.is_file():
        raise ValueError(f"profile '{name}' has no priors ({path.name} not in {path.parent})")
    return path


def load_priors(name_or_path="hardware"):
    """{setting: {"range": (low, high), "shape": str, "reason": str}} of a priors file (a shipped
    profile's name or a TOML path); every key a known setting, every range inside its declared
    range, every entry with a reason."""
    import math

    from . import config
    path = Path(name_or_path) if str(name_or_path).endswith(".toml") else priors_path(name_or_path)
    try:
        table = presets.tomllib.loads(path.read_text())
    except (OSError, presets.tomllib.TOMLDecodeError) as err:
        raise ValueError(f"{path}: {err}") from None
    from . import load_model

    known = set(config.known_keys())
    model = load_model()
    out = {}
    for key, entry in table.items():
        where = f"{path}: [\"{key}\"]"
        if key not in known:
            raise ValueError(f"{where}: not a setting")
        if not isinstance(entry, dict) or set(entry) != {"range", "shape", "reason"}:
            raise ValueError(f"{where}: needs exactly range, shape and reason, has {sorted(entry) if isinstance(entry, dict) else entry!r}")
        lo_hi = entry["range"]
        if (not isinstance(lo_hi, list) or len(lo_hi) != 2 or
                not all(isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v) for v in lo_hi)
                or lo_hi[0] > lo_hi[1]):
            raise ValueError(f"{where}: range must be [low, high], finite, low <= high, not {lo_hi!r}")
        if entry["shape"] not in PRIOR_SHAPES:
            raise ValueError(f"{where}: shape {entry['shape']!r} is not one of {', '.join(PRIOR_SHAPES)}")
        if entry["shape"] == "loguniform" and lo_hi[0] <= 0:
            raise ValueError(f"{where}: a log-uniform range must be positive, not {lo_hi!r}")
        if not isinstance(entry["reason"], str) or not entry["reason"].strip():
            raise ValueError(f"{where}: the reason is empty")
        for bound in lo_hi:  # both ends must be values the run accepts (the C++ declared range)
            try:
                config.resolve("hover", overrides={key: float(bound)}).build().validate(model)
            except Exception as err:  # ValueError (type) or ModelError (range), both named
                raise ValueError(f"{where}: range end {bound}: {err}") from None
        out[key] = {"range": (float(lo_hi[0]), float(lo_hi[1])), "shape": entry["shape"],
                    "reason": " ".join(entry["reason"].split())}
    return out
