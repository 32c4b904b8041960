"""The settings of a run as a tree of dotted keys: the one owner of what a setting is.

Every setting is a field of `spidar._core.Scenario` or of a struct inside it, declared once in
C++ with its unit, its range and its doc (each bound class's `schema()`); this module reads
that tree and does everything keyed by name: list the keys (`flatten`, `known_keys`), check a
value's type against its key (`check_value`, `normalize`), set values on a Scenario (`apply`),
and parse the values written in key=value pairs and TOML files (`parse_value`, `parse_pairs`,
`flatten_tables`). The ranges are checked by C++ when a loop is built; a refused value names
the key as written here ("sim.joint_servo.backlash").

Keys: "duration", "sim.rotor_noise", "gains.kf_p", "allocation.vectoring.min_thrust". A vector
setting (size 3) also takes a component key: "gains.kf_p.2" is the z element of gains.kf_p.
A list of tables (external_wrenches) is checked field by field.
"""
import ast
import difflib

import numpy as np

from . import _core

# Keys of a mission's phase fields: phases.<index>.<field> (set in the mission's tables).
PHASE_PREFIX = "phases."


# ---------------------------------------------------------------------------------------
# The tree, from the bound classes' schemas
# ---------------------------------------------------------------------------------------

def schema(cls):
    """{field name: schema entry} of a bound settings class (its `schema()`, in order)."""
    return {entry["name"]: entry for entry in cls.schema()}


def _is_enum(value):
    return hasattr(type(value), "__members__") and hasattr(value, "name")


def _is_struct(value):
    return type(value).__module__ == _core.__name__ and not _is_enum(value)


def _items_class(key):
    """The class of the items of a list-of-tables setting (external_wrenches)."""
    entry = _entry(key)
    return entry["type"] if entry and entry["kind"] == "list" else None


def _entry(key):
    """The schema entry of a dotted key (None if it is not a field)."""
    cls = _core.Scenario
    *path, leaf = key.split(".")
    for part in path:
        entry = schema(cls).get(part)
        if entry is None or entry["kind"] != "struct":
            return None
        cls = entry["type"]
    return schema(cls).get(leaf)


def plain(value):
    """A setting's value as JSON/TOML can hold it: float, int, bool, list of floats, enum name,
    list of tables (external_wrenches)."""
    if isinstance(value, list) and value and _is_struct(value[0]):
        return [{name: plain(getattr(item, name)) for name in type(item).fields()} for item in value]
    if _is_enum(value):
        return value.name
    if isinstance(value, np.ndarray):
        return [float(v) for v in value.ravel()]
    if isinstance(value, (bool, np.bool_)):
        return bool(value)
    if isinstance(value, (int, np.integer)):
        return int(value)
    if isinstance(value, (float, np.floating)):
        return float(value)
    return value


def flatten(scenario):
    """Every dotted key of `scenario` with its current value (plain Python types: float, int,
    bool, list of 3 floats, enum member name, list of tables), sorted by key."""
    out = {}

    def walk(obj, prefix):
        for name, entry in schema(type(obj)).items():
            value = getattr(obj, name)
            if entry["kind"] == "struct":
                walk(value, prefix + name + ".")
            else:
                out[prefix + name] = plain(value)

    walk(scenario, "")
    return dict(sorted(out.items()))


def raw(scenario, key):
    """The bound value at a dotted key (enum members and numpy arrays as they are)."""
    obj = scenario
    for part in key.split("."):
        obj = getattr(obj, part)
    return obj


_REFERENCE = None


def known_keys():
    """Every key of the settings with its default value."""
    global _REFERENCE
    if _REFERENCE is None:
        _REFERENCE = flatten(_core.Scenario())
    return _REFERENCE


def describe(key):
    """What the schema says of a key: its unit, what it allows and its doc."""
    entry = _entry(split_component(key, known_keys())[0])
    if entry is None:
        raise unknown(key, known_keys())
    return {"unit": entry["unit"], "allowed": entry["allowed"], "doc": entry["doc"], "kind": entry["kind"]}


# ---------------------------------------------------------------------------------------
# Checking keys and values
# ---------------------------------------------------------------------------------------

def unknown(key, keys, also=""):
    near = difflib.get_close_matches(key, list(keys), n=3, cutoff=0.6)
    if not near:  # a typo in the leaf: offer the keys of the same group
        group = key.rpartition(".")[0]
        near = [k for k in keys if group and k.startswith(group + ".")][:6]
    hint = f"; did you mean {', '.join(near)}?" if near else "; `spidar.config.flatten(scenario)` lists the keys"
    return ValueError(f"unknown setting '{key}'{hint}{also}")


def _kind(current):
    if isinstance(current, bool):
        return "a bool (true/false)"
    if isinstance(current, int):
        return "an int"
    if isinstance(current, float):
        return "a float"
    if isinstance(current, list):
        return f"a list of {len(current)} floats"
    return "an enum member's name"


def _number(value):
    return isinstance(value, (int, float, np.integer, np.floating)) and not isinstance(value, (bool, np.bool_))


def _check_struct_list(key, value):
    """A list of tables (or of the bound structs) for a list-of-tables key, as plain dicts."""
    cls = _items_class(key)
    fields = cls.fields()
    if not isinstance(value, (list, tuple)):
        raise ValueError(f"setting '{key}' expects a list of tables with fields {', '.join(fields)}, "
                         f"got {value!r} ({type(value).__name__})")
    out = []
    for i, item in enumerate(value):
        if isinstance(item, cls):
            item = {name: plain(getattr(item, name)) for name in fields}
        if not isinstance(item, dict):
            raise ValueError(f"setting '{key}[{i}]' expects a table, got {item!r} ({type(item).__name__})")
        extra = sorted(set(item) - set(fields))
        if extra:
            raise ValueError(f"setting '{key}[{i}]' has unknown field(s) {', '.join(extra)}; "
                             f"known: {', '.join(fields)}")
        if "link" not in item:
            raise ValueError(f"setting '{key}[{i}]' needs a 'link'")
        if not isinstance(item["link"], str):
            raise ValueError(f"setting '{key}[{i}].link' expects a string (a link's name), "
                             f"got {item['link']!r} ({type(item['link']).__name__})")
        defaults = {name: plain(getattr(cls(item["link"]), name)) for name in fields}
        out.append({name: check_value(f"{key}[{i}].{name}", item.get(name, defaults[name]), defaults[name])
                    for name in fields})
    return out


def check_value(key, value, current):
    """`value` converted to the type of `current` (the key's value now), or a ValueError naming
    the key, the expected type and what was given."""
    def refuse(expected=None):
        return ValueError(f"setting '{key}' expects {expected or _kind(current)}, "
                          f"got {value!r} ({type(value).__name__})")

    if _items_class(key) is not None:
        return _check_struct_list(key, value)
    if isinstance(current, bool):
        if not isinstance(value, (bool, np.bool_)):
            raise refuse()
        return bool(value)
    if isinstance(current, int):
        if not isinstance(value, (int, np.integer)) or isinstance(value, (bool, np.bool_)):
            raise refuse()
        return int(value)
    if isinstance(current, float):
        if not _number(value):
            raise refuse()
        return float(value)
    if isinstance(current, list):
        if isinstance(value, np.ndarray):
            value = value.tolist()
        if not isinstance(value, (list, tuple)) or len(value) != len(current) or not all(map(_number, value)):
            raise refuse()
        return [float(v) for v in value]
    if isinstance(current, str) and key.endswith(".link"):  # a struct field holding a name
        if not isinstance(value, str):
            raise refuse("a string")
        return value
    if isinstance(current, str):  # an enum, by member name
        names = known_enum_names(key)
        if _is_enum(value):
            value = value.name
        if not isinstance(value, str) or value.upper() not in {n.upper() for n in names}:
            raise refuse(f"one of {', '.join(names)}")
        return next(n for n in names if n.upper() == value.upper())
    raise refuse()  # pragma: no cover - every bound type is handled above


def known_enum_names(key):
    return list(_entry(key)["type"].__members__)


def split_component(key, keys):
    """("gains.kf_p", 2) for "gains.kf_p.2" when gains.kf_p is a vector, else (key, None)."""
    head, _, tail = key.rpartition(".")
    if tail.isdigit() and isinstance(keys.get(head), list) and _items_class(head) is None:
        index = int(tail)
        if index >= len(keys[head]):
            raise ValueError(f"setting '{key}': '{head}' has {len(keys[head])} components (0..{len(keys[head]) - 1})")
        return head, index
    return key, None


def reference_value(key):
    """The value of `key` (a component key too) in a default Scenario: it fixes the key's type.
    Raises ValueError for an unknown key, naming the nearest known ones."""
    keys = known_keys()
    base, index = split_component(key, keys)
    if base not in keys:
        raise unknown(key, keys)
    return keys[base] if index is None else keys[base][index]


def normalize(overrides, parameters=None):
    """Checked overrides: keys with "__" read as ".", every key a setting, a parameter of the
    run's preset (`parameters`: {name: default}) or a phase field (phases.<i>.<field>, checked
    against the mission when it is built), every value of its key's type (floats as floats,
    vectors as lists). Raises ValueError naming the first bad key."""
    parameters = parameters or {}
    out = {}
    for key, value in dict(overrides or {}).items():
        key = key.replace("__", ".")
        if key.startswith(PHASE_PREFIX):
            out[key] = value
        elif key in parameters:
            out[key] = check_value(key, value, parameters[key])
        else:
            try:
                out[key] = check_value(key, value, reference_value(key))
            except ValueError as err:
                if parameters and str(err).startswith("unknown setting"):
                    raise ValueError(f"{err} (nor a parameter of this preset: {', '.join(parameters)})") from None
                raise
    return out


def apply(scenario, overrides):
    """Set checked settings `overrides` (no parameters or phase keys) on `scenario` in place."""
    keys = known_keys()
    for key, value in overrides.items():
        base, index = split_component(key, keys)
        *path, leaf = base.split(".")
        target = scenario
        for part in path:
            target = getattr(target, part)
        current = getattr(target, leaf)
        if index is not None:
            vector = np.array(current, dtype=float)
            vector[index] = value
            value = vector
        elif _is_enum(current):
            value = type(current).__members__[value]
        elif _items_class(base) is not None:
            cls = _items_class(base)
            value = [cls(**item) for item in value]
        try:
            setattr(target, leaf, value)
        except ValueError as err:  # a value the C++ type cannot hold (a negative seed, ...)
            raise ValueError(f"setting '{key}': {err}") from None
    return scenario


# ---------------------------------------------------------------------------------------
# Values as written in key=value pairs and TOML tables
# ---------------------------------------------------------------------------------------

def parse_value(text):
    """A key=value value: a Python literal (number, True/False, list), else the string (enum
    names such as NLOPT_SLSQP). TOML spellings true/false are accepted too."""
    lowered = text.strip().lower()
    if lowered in ("true", "false"):
        return lowered == "true"
    try:
        return ast.literal_eval(text.strip())
    except (ValueError, SyntaxError):
        return text.strip()


def parse_pairs(pairs):
    """{"key": value} from ["key=value", ...] (values parsed by `parse_value`)."""
    out = {}
    for item in pairs or []:
        key, sep, value = item.partition("=")
        if not sep or not key.strip():
            raise ValueError(f"expected key=value, got '{item}'")
        out[key.strip()] = parse_value(value)
    return out


def flatten_tables(table, prefix=""):
    """Dotted keys of nested TOML tables: [gains] kf_p = [...] is gains.kf_p."""
    out = {}
    for key, value in table.items():
        if isinstance(value, dict):
            out.update(flatten_tables(value, f"{prefix}{key}."))
        else:
            out[prefix + key] = value
    return out
