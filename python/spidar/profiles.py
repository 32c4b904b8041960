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

