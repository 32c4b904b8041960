"""Every setting's range, from its one declaration in C++ (each bound class's schema(): the
field's kind, unit and range): for each key of config.known_keys and each phase's fields,
values outside the declared range and values of a wrong type are refused before the run with a
ValueError that names the key, the value given and what is allowed. Every number must declare
a range (test_every_number_declares_a_range), so a new setting cannot escape this test; a few
anchors check declarations against the paper's and the hardware's meaning, and the relations
between settings (one bounded by another) are listed by hand."""
import math
import re

import pytest

from spidar import _core, config, experiments, missions, settings

NAN, INF = math.nan, math.inf


def _entries(cls, prefix=""):
    """(key, schema entry) of every leaf field of a bound settings class, nested ones by path."""
    for name, entry in settings.schema(cls).items():
        if entry["kind"] == "struct":
            yield from _entries(entry["type"], f"{prefix}{name}.")
        else:
            yield prefix + name, entry


SETTINGS = dict(_entries(_core.Scenario))
PHASE_FIELDS = {(kind, name): entry for kind, cls in missions.PHASES.items() for name, entry in settings.schema(cls).items()}


def _outside(r, integer):
    """Values just outside a declared range, and the non-finite ones it refuses."""
    step = 1 if integer else None
    values = []
    for bound, open_, sign in ((r["lo"], r["lo_open"], -1), (r["hi"], r["hi_open"], +1)):
        if math.isfinite(bound):
            values.append(bound + sign * (step or 1e-3 * max(1.0, abs(bound))))
            if open_:
                values.append(int(bound) if integer else bound)
    if not integer:
        values += [NAN] + ([] if r["inf_ok"] else [INF]) + ([-INF] if math.isfinite(r["lo"]) else [])
    return values


def bad_values(entry):
    kind, r = entry["kind"], entry["range"]
    if kind == "bool":
        return [2, "yes"]
    if kind == "enum":
        return ["NO_SUCH_MEMBER", 3]
    if kind == "vector":
        outside = [v for v in _outside(r, False) if not math.isnan(v)]
        return [[v, 0.0, 0.0] for v in outside[:1]] + [[0.0, NAN, 0.0], [1.0, 2.0]]
    if kind in ("int", "float"):
        wrong = ["abc", [1.0, 2.0], True] + ([1.5] if kind == "int" else [])
        return _outside(r, kind == "int") + wrong
    return []


def test_every_number_declares_a_range():
    for key, entry in {**SETTINGS, **{f"{k}.{f}": e for (k, f), e in PHASE_FIELDS.items()}}.items():
        if entry["kind"] in ("float", "int", "vector", "vectors", "optional_vector"):
            assert entry["range"] is not None, f"{key}: a number without a declared range"
            assert entry["unit"] is not None and entry["doc"], f"{key}: no unit or doc declared"


def test_the_key_tree_is_the_declared_one():
    # Every setting the config layer knows is a declared field, and the other way round.
    keys = set(config.known_keys())
    assert keys == set(SETTINGS)


# Anchors: declarations checked against what they mean (a wrong declaration fails here).
ANCHORS = {
    "sim.dt": "> 0 and finite",
    "control_rate": "> 0 and finite",
    "duration": ">= 0 and finite (0: no limit)",
    "gains.kf_p": ">= 0 and finite",
    "allocation.w1": "> 0 and finite",
    "allocation.w2": ">= 0 and finite",
    "allocation.vectoring.min_cos_theta": "in [0, 1)",
    "joint_profile_speed": "in (0, 1]",
    "sim.seed": ">= 0",
    "sim.joint_servo.backlash": "in [0, 0.5]",
    "sim.joint_servo.pwm_limit": "in (0, 885]",
    "sim.thrust_spread_std": "in [0, 0.5] (0: none)",
}


@pytest.mark.parametrize("key", sorted(ANCHORS))
def test_anchor_declarations(key):
    assert key in SETTINGS, f"{key} is not declared"
    assert SETTINGS[key]["allowed"] == ANCHORS[key]


def _texts(value):
    """How a value may be spelled in a message (Python repr or C++ stream)."""
    if isinstance(value, float):
        return {repr(value), f"{value:g}", str(value).lower()}
    if isinstance(value, list):
        return {repr(value), " ".join(f"{v:g}" for v in value), "[" + " ".join(f"{v:g}" for v in value) + "]"}
    return {repr(value), str(value)}


def _assert_refused(run, name, value):
    with pytest.raises(ValueError) as err:
        run()
    message = re.sub(r"\[ +", "[", re.sub(r" +", " ", str(err.value)))
    leaf = name.rpartition(".")[2]
    assert leaf in message, f"{name} = {value!r}: the message does not name it: {message}"
    assert any(t in message for t in _texts(value)), f"{name} = {value!r}: the message lacks the value: {message}"
    assert any(w in message for w in ("must", "expects", "allowed")), \
        f"{name} = {value!r}: the message does not say what is allowed: {message}"


CASES = [(key, value) for key, entry in sorted(SETTINGS.items()) for value in bad_values(entry)]


@pytest.mark.parametrize("key,value", CASES, ids=[f"{k}={v!r}" for k, v in CASES])
def test_a_bad_setting_is_refused_before_the_run(model, key, value):
    _assert_refused(lambda: experiments.loop("hover", model, **{key: value}), key, value)


PHASE_NEEDS = {"FlyTo": {"waypoints": [[0.0, 0.0, 1.0]]}, "Control": {"callback": lambda tick: None}}
PHASE_CASES = [(kind, name, value) for (kind, name), entry in sorted(PHASE_FIELDS.items())
               for value in bad_values(entry)]


@pytest.mark.parametrize("kind,field,value", PHASE_CASES, ids=[f"{k}.{f}={v!r}" for k, f, v in PHASE_CASES])
def test_a_bad_phase_field_is_refused_before_the_run(model, kind, field, value):
    table = {"type": kind, **PHASE_NEEDS.get(kind, {}), field: value}
    # A Control phase is built from Python (its callable cannot be written in a table).
    mission = (lambda: [missions.PHASES[kind](**{k: v for k, v in table.items() if k != "type"})]) \
        if kind == "Control" else (lambda: [table])
    _assert_refused(lambda: experiments.loop(model=model, mission=mission()), field, value)


# Relations between settings, and bounds that depend on the robot: by hand.
RELATIONS = [
    ({"log_rate": 100.5}, "log_rate", 100.5),                  # at most control_rate
    ({"log_rate": 30.0}, "log_rate", 30.0),                    # divides control_rate
    ({"control_rate": 300.0}, "control_rate", 300.0),          # divides the physics rate
    ({"control_rate": 5000.0}, "control_rate", 5000.0),        # not faster than the physics
    ({"sim.mocap_rate": 2000.0}, "mocap_rate", 2000.0),        # at most the physics rate
    ({"sim.battery_voltage": 26.0}, "battery_voltage", 26.0),  # at most battery_full_voltage
    ({"sim.contact_damping": 10.0}, "contact_damping", 10.0),  # needs a stiffness
    ({"joint_torque_reserve": 6.5}, "joint_torque_reserve", 6.5),  # below the torque bound
]


@pytest.mark.parametrize("overrides,name,value", RELATIONS, ids=[str(r[0]) for r in RELATIONS])
def test_relations_are_refused_by_name(model, overrides, name, value):
    _assert_refused(lambda: experiments.loop("hover", model, **overrides), name, value)


@pytest.mark.parametrize("name,value", [("lift_leg", 4), ("lift_leg", -1), ("lift_hold", -1.0), ("lift_pitch", NAN),
                                        ("load_transfer_time", -0.5), ("settle_time", -1.0)])
def test_a_bad_preset_parameter_is_refused_naming_the_phase_field_and_the_parameter(model, name, value):
    with pytest.raises(ValueError) as err:
        experiments.loop("leg_lift", model, **{name: value})
    assert name in str(err.value) and "must" in str(err.value), str(err.value)


@pytest.mark.parametrize("field,value", [("force", [NAN, 0, 0]), ("torque", [0, INF, 0]), ("point", [0, 0, NAN]),
                                         ("start", NAN), ("stop", NAN), ("start", "abc"), ("link", 3),
                                         ("link", "no_such_link"), ("known", "yes")])
def test_external_wrenches_are_checked_by_field(model, field, value):
    table = {"link": "foot1", "force": [0.0, 0.0, 1.0], field: value}
    _assert_refused(lambda: experiments.loop("hover", model, external_wrenches=[table]), field, value)


def test_a_good_value_at_the_edge_of_a_range_runs(model):
    # The declared ranges are not stricter than the checks: their closed ends are accepted.
    lp = experiments.loop("hover", model, duration=0.05, **{"gains.kf_i": [0.0, 0.0, 0.0], "gains.integral_limit": 0.0,
                                                     "log_rate": 100.0, "sim.thrust_spread_std": 0.5,
                                                     "sim.mocap_latency": 1.0, "joint_filter_time": 0.0})
    lp.run()
    assert lp.done and lp.rows == 5
